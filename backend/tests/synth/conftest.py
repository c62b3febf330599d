from __future__ import annotations

import pytest
from hypothesis import strategies as st

from tracklabel.synth import SynthVideo, generate

# Small videos keep hypothesis fast; the sizes still cover the 64 px minimum and odd shapes.
video_args = st.fixed_dictionaries(
    {
        "seed": st.integers(0, 2**32),
        "num_frames": st.integers(1, 30),
        "width": st.integers(64, 200),
        "height": st.integers(64, 160),
        "num_objects": st.integers(0, 4),
        "stamp": st.booleans(),
    }
)


@pytest.fixture(scope="session")
def demo_video() -> SynthVideo:
    """The demo's size: 96 frames at 512 x 384, stamped."""
    return generate(2024, 96, 512, 384, stamp=True)


@pytest.fixture(scope="session")
def small_video() -> SynthVideo:
    return generate(5, 24, 160, 120, num_objects=3)
