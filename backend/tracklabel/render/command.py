"""``tracklabel kubric-render``: a MOVi-like scene rendered with Blender, tracks from its geometry.

``register(app)`` adds the command. Nothing heavy is imported until it runs (numpy, bpy): the
CLI stays fast (tests/test_cli_imports.py), and without the ``render`` extra only this command
fails, with a message saying what to install.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def kubric_render_command(
    out: Path, seed: int, frames: int, size: str, objects: int, samples: int, fps: float
) -> None:
    from tracklabel.cli import err, fail, progress_bar

    try:
        width, height = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise fail(f"--size must look like 256x256, not {size!r}") from None
    if not 1 <= samples <= 4096:
        raise fail(f"--samples must be 1..4096, got {samples}")
    if out.suffix != ".npz":
        raise fail(f"OUT must be a .npz file name, got {out.name!r}")
    if out.is_dir():
        raise fail(f"{out} is a folder; OUT names the .npz file to write")
    if not out.parent.is_dir():
        raise fail(f"{out.parent} is not a folder")

    from tracklabel.render import blender
    from tracklabel.render.scene import make_scene, surface_points
    from tracklabel.render.tracks import kubric_arrays
    from tracklabel.synth.io import save_npz

    try:
        scene = make_scene(seed, frames, width, height, num_objects=objects, fps=fps)
    except ValueError as exc:
        raise fail(str(exc)) from None
    try:
        import_s = blender.load()
        with progress_bar() as bar:
            task = bar.add_task("render", total=frames)
            rendered, timing = blender.render(
                scene, samples=samples, progress=lambda done, _n: bar.update(task, completed=done)
            )
    except (blender.RenderUnavailable, blender.RenderFailed) as exc:
        raise fail(str(exc)) from None
    arrays = kubric_arrays(scene, surface_points(scene), rendered)
    # Written beside OUT and moved over it: a failed run leaves no partial file behind.
    partial = out.with_name(f".{out.name}.partial")
    try:
        save_npz(partial, arrays)
        partial.replace(out)
    finally:
        partial.unlink(missing_ok=True)
    n = int(arrays["target_points"].shape[0])
    seen = float((~arrays["occluded"]).mean()) if n else 0.0
    err.print(
        f"rendered {frames} frames ({width}×{height}, {len(scene.cubes)} cubes, {samples} "
        f"samples) in {timing.render_s:.1f} s (import bpy {import_s:.1f} s, scene "
        f"{timing.setup_s:.1f} s); wrote {n} tracks ({seen:.0%} of points visible) to {out}",
        highlight=False,
        soft_wrap=True,
    )


def register(app: typer.Typer) -> None:
    @app.command("kubric-render")
    def kubric_render_cli(
        out: Annotated[Path, typer.Argument(metavar="OUT", help="the .npz to write")],
        seed: int = 0,
        frames: Annotated[int, typer.Option(help="number of frames")] = 24,
        size: Annotated[str, typer.Option(help="WxH")] = "256x256",
        objects: Annotated[int, typer.Option(help="number of cubes (2..8)")] = 4,
        samples: Annotated[int, typer.Option(help="Cycles samples per pixel")] = 16,
        fps: float = 12.0,
    ) -> None:
        """Render a MOVi-like scene with Blender (cubes falling and sliding on a floor, a moving
        camera) and write its point tracks, computed from the scene's geometry and rendered
        depth, as a Kubric .npz for `tracklabel import-kubric`. Needs the extra
        `tracklabel[render]` (bpy)."""
        kubric_render_command(out, seed, frames, size, objects, samples, fps)
