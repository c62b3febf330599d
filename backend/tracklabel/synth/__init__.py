"""Synthetic videos with exact ground-truth point tracks (a pure module: numpy and OpenCV only).

Textured objects (each its own texture and silhouette) move by rotation, isotropic scale and
translation over a slowly panning textured background and occlude each other in a fixed depth
order; object 1 leaves the frame and comes back. Rendering samples the nearest texel for every
pixel centre, and the tracks are texel centres mapped by the same poses, so the ground truth is
exact: at a visible point's pixel the frame shows that point's own texel (motion.py explains why),
and occlusion is read from the rendered masks. Output follows the Kubric form of FORMATS.md; see
stamp.py for the optional frame-index stamp that browser tests decode.
"""

from tracklabel.synth.generate import GENERATOR_VERSION, SynthVideo, generate
from tracklabel.synth.io import SynthPaths, load_kubric_npz, write_synthetic
from tracklabel.synth.render import RenderedFrame, Scene, render_frame
from tracklabel.synth.stamp import StampLayout, read_frame_stamp, stamp_frame_index, stamp_layout

__all__ = [
    "GENERATOR_VERSION",
    "RenderedFrame",
    "Scene",
    "StampLayout",
    "SynthPaths",
    "SynthVideo",
    "generate",
    "load_kubric_npz",
    "read_frame_stamp",
    "render_frame",
    "stamp_frame_index",
    "stamp_layout",
    "write_synthetic",
]
