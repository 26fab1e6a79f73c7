"""``burnish view``: the interactive viewer (a moderngl-window window).

Mouse: left-drag orbits, right- or middle-drag (or shift + left-drag) pans, the wheel zooms.
Keys: T technique (mdf → normal-map → none), D deformation override (material → none → linear
→ smooth), E environment on/off, S screenshot (PNG of the window as shown), Esc quits.
A text line at the top left shows the technique, the deformation, the environment and the
frame time (render + glFinish).
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from burnish.errors import UsageError

from burnish.tools.validate.reading import USD_SUFFIXES

from .render_cli import DEFORMATIONS, TECHNIQUES, TONEMAPS, load_scene

#: The D key cycles through these; None = each material's own mode.
DEFORMATION_CYCLE = (None,) + DEFORMATIONS
#: Radians of orbit per pixel of mouse drag.
ORBIT_RATE = 0.008
#: Distance factor per wheel step.
ZOOM_STEP = 1.1
#: Pitch stops short of the poles, where yaw is undefined.
MAX_PITCH = math.radians(89.0)
TEXT_HEIGHT = 16.0     # pixels

EPILOG = """\
examples:
  burnish view samples/fig13-ashikhmin-shirley-object.gltf
  burnish view samples/fig13-ashikhmin-shirley-object.gltf --env samples/environments/studio.exr --samples 32
  burnish view samples/usd/fig12-scratched-plate-point-light.usdc           a USD stage
  xvfb-run -a burnish view samples/rotation-test.gltf --frames 10 --keys TS --screenshot-dir .
      without a display: scripted, press T then S (screenshots never overwrite: NAME-TECHNIQUE-DEFORMATION-NNNN.png)

controls:
  left-drag orbit, right/middle-drag or shift+left-drag pan, wheel zoom
  T technique (mdf, normal-map, none)   D deformation override (material, none, linear, smooth)
  E environment on/off   S screenshot (PNG)   Esc quit
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "view", help="interactive viewer window (orbit, techniques, screenshots)",
        description="Open a window on a glTF asset, rendered with the reference viewer's shaders.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("asset", metavar="ASSET", help="a .gltf, .glb or USD (.usda, .usdc, .usd, .usdz) file")
    parser.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), default=(960, 720),
                        help="window size (default 960 720)")
    parser.add_argument("--env", metavar="FILE|none", default="none", help="equirect .hdr/.exr, or none")
    parser.add_argument("--env-rotation", type=float, default=0.0, metavar="DEG")
    parser.add_argument("--env-intensity", type=float, default=1.0, metavar="X")
    parser.add_argument("--samples", type=int, default=16, metavar="N",
                        help="environment samples per pixel (default 16: interactive on a CPU rasterizer)")
    parser.add_argument("--technique", choices=TECHNIQUES, default="mdf")
    parser.add_argument("--exposure", type=float, default=0.0, metavar="EV")
    parser.add_argument("--tonemap", choices=TONEMAPS, default="pbr-neutral")
    parser.add_argument("--screenshot-dir", default=".", metavar="DIR",
                        help="where S writes PNGs, ASSET-TECHNIQUE-DEFORMATION-NNNN.png, never overwriting (default .)")
    parser.add_argument("--frames", type=int, default=None, metavar="N",
                        help="close after N frames (for scripted checks)")
    parser.add_argument("--keys", default="", metavar="KEYS",
                        help="press these keys, one per frame from the first (for scripted checks), e.g. TDES")
    parser.set_defaults(func=run)


@dataclass
class Orbit:
    """An orbit camera: yaw/pitch (radians) and distance around a target, plus the lens."""

    target: np.ndarray
    yaw: float
    pitch: float
    distance: float
    yfov: float
    radius: float        # of the scene, for near/far planes and pan speed

    def eye(self) -> np.ndarray:
        return self.target + self.distance * np.array([
            math.sin(self.yaw) * math.cos(self.pitch), math.sin(self.pitch),
            math.cos(self.yaw) * math.cos(self.pitch)])

    def view(self, aspect: float):
        from .camera import View, look_at, perspective

        eye = self.eye()
        znear = max(self.distance - 2.0 * self.radius, 1e-3 * self.distance)
        return View(look_at(eye, self.target), perspective(self.yfov, aspect, znear, self.distance + 2.0 * self.radius),
                    np.append(eye, 1.0))

    @classmethod
    def initial(cls, scene, aspect: float) -> "Orbit":
        """Start at the asset's first camera (looking where it looks), else frame the bounds."""
        from .camera import DEFAULT_PITCH, DEFAULT_YFOV, FRAMING_MARGIN, bounding_sphere

        centre, radius = bounding_sphere(scene)
        if scene.cameras and scene.cameras[0].type == "perspective":
            camera = scene.cameras[0]
            world = np.asarray(camera.world, float)
            eye = world[:3, 3]
            forward = -world[:3, 2] / np.linalg.norm(world[:3, 2])
            distance = max(float(np.dot(centre - eye, forward)), 1e-3 * radius)
            back = -forward
            return cls(eye + distance * forward, math.atan2(back[0], back[2]), math.asin(np.clip(back[1], -1, 1)),
                       distance, camera.yfov, radius)
        half = 0.5 * min(DEFAULT_YFOV, 2.0 * math.atan(math.tan(0.5 * DEFAULT_YFOV) * aspect))
        return cls(centre, 0.0, math.radians(DEFAULT_PITCH), FRAMING_MARGIN * radius / math.sin(half),
                   DEFAULT_YFOV, radius)


def status_line(settings, has_environment: bool, frame_ms: float) -> str:
    """The on-screen line: technique, deformation override, environment, frame time."""
    deformation = settings.deformation or "material"
    env = ("on" if settings.use_environment else "off") if has_environment else "none"
    return f"{settings.technique} | deformation: {deformation} | env: {env} | {frame_ms:.1f} ms"


def _check(args) -> None:
    width, height = args.size
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        raise UsageError(f"--size {width} {height}: the window must be 64 to 8192 pixels per side")
    if not 1 <= args.samples <= 4096:
        raise UsageError(f"--samples must be from 1 to 4096, got {args.samples}")
    if args.frames is not None and args.frames < 1:
        raise UsageError(f"--frames must be ≥ 1, got {args.frames}")
    unknown = set(args.keys.upper()) - set("TDES ")
    if unknown:
        raise UsageError(f"--keys: only T, D, E and S can be scripted, got {''.join(sorted(unknown))}")
    if not Path(args.screenshot_dir).is_dir():
        raise UsageError(f"--screenshot-dir {args.screenshot_dir}: folder does not exist")
    asset = Path(args.asset)
    if asset.suffix.lower() not in (".gltf", ".glb", *USD_SUFFIXES):
        raise UsageError(f"{args.asset}: not a glTF asset or USD stage (expected .gltf, .glb, "
                         f"{', '.join(USD_SUFFIXES)})")
    if not asset.is_file():
        raise UsageError(f"{args.asset}: file not found")
    for name in ("env_rotation", "env_intensity", "exposure"):
        if not math.isfinite(getattr(args, name)):
            raise UsageError(f"--{name.replace('_', '-')} must be a finite number")


NO_DISPLAY = ("burnish view needs a display{why}: run it as xvfb-run -a burnish view {asset} ..., "
              "or render still images with burnish render {asset} -o out.png")


def _has_display() -> bool:
    """A window system to open a window on (X11 or Wayland; other platforms always have one)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def screenshot_path(folder: Path, asset: str, settings) -> Path:
    """``ASSET-TECHNIQUE-DEFORMATION-NNNN.png`` with the first NNNN not taken in ``folder``."""
    deformation = settings.deformation or "material"
    stem = f"{Path(asset).stem}-{settings.technique}-{deformation}"
    number = 1
    while (path := folder / f"{stem}-{number:04d}.png").exists():
        number += 1
    return path


def run(args: argparse.Namespace) -> int:
    _check(args)
    if not _has_display():
        raise UsageError(NO_DISPLAY.format(why=" (DISPLAY is not set)", asset=args.asset))
    scene = load_scene(args.asset, args.env, args.env_rotation, args.env_intensity)
    for warning in scene.warnings:
        print(f"burnish view: warning: {warning}", file=sys.stderr)
    import moderngl_window

    window_class = _window_class()
    window_class.title = f"burnish view — {Path(args.asset).name}"
    window_class.window_size = tuple(args.size)
    window_class.scene = scene
    window_class.options = args
    try:
        # A non-empty list: moderngl-window parses sys.argv when given an empty one.
        moderngl_window.run_window_config(window_class, args=["--window", "pyglet"])
    except Exception as error:  # noqa: BLE001 - a display or driver problem, not a bug to trace
        if "display" in str(error).lower() or "context" in str(error).lower():
            first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            raise UsageError(NO_DISPLAY.format(why=f" ({first})", asset=args.asset)) from None
        raise
    return 0


def _window_class():
    """The WindowConfig subclass (built on first use: moderngl-window is imported lazily)."""
    import moderngl
    import moderngl_window
    from moderngl_window.text.bitmapped import TextWriter2D

    from .camera import headlight
    from .output import write_display_png
    from .programs import ProgramCache
    from .renderer import Renderer, RenderSettings

    class ViewerWindow(moderngl_window.WindowConfig):
        gl_version = (4, 1)
        log_level = logging.WARNING   # moderngl-window logs the GL context at INFO
        resizable = True
        vsync = False
        aspect_ratio = None
        clear_color = None
        scene = None
        options = None

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            args = self.options
            w, h = self.wnd.buffer_size
            self.orbit = Orbit.initial(self.scene, w / h)
            if not self.scene.lights and self.scene.environment is None:
                self.scene.lights.append(headlight(self.orbit.view(w / h)))
            self.programs = ProgramCache(self.ctx)
            self.renderer = Renderer(self.ctx, self.scene, programs=self.programs)
            self.settings = RenderSettings(w, h, technique=args.technique, samples=args.samples)
            self.display = self.programs.get(
                "background.vert", "display.frag", ("TONEMAP_PBR_NEUTRAL",) if args.tonemap == "pbr-neutral" else ())
            self.display_vao = self.ctx.vertex_array(self.display, [])
            self.text = TextWriter2D()
            self.frame_ms = 0.0
            self.frame = 0
            self.pending_keys = list(args.keys.upper().replace(" ", ""))
            self.screenshot_requested = False
            self.screenshots = 0

        # input

        def press(self, letter: str) -> None:
            s = self.settings
            if letter == "T":
                self.settings = replace(s, technique=TECHNIQUES[(TECHNIQUES.index(s.technique) + 1) % len(TECHNIQUES)])
            elif letter == "D":
                i = DEFORMATION_CYCLE.index(s.deformation)
                self.settings = replace(s, deformation=DEFORMATION_CYCLE[(i + 1) % len(DEFORMATION_CYCLE)])
            elif letter == "E":
                self.settings = replace(s, use_environment=not s.use_environment)
            elif letter == "S":
                self.screenshot_requested = True

        def on_key_event(self, key, action, modifiers):
            keys = self.wnd.keys
            if action != keys.ACTION_PRESS:
                return
            for letter in "TDES":
                if key == getattr(keys, letter):
                    self.press(letter)

        def on_mouse_drag_event(self, x, y, dx, dy):
            buttons = self.wnd.mouse_states
            pan = buttons.right or buttons.middle or self.wnd.modifiers.shift
            if pan:
                view = self.orbit.view(1.0).view
                right, up = view[0, :3], view[1, :3]
                scale = 2.0 * self.orbit.distance * math.tan(0.5 * self.orbit.yfov) / max(self.wnd.buffer_height, 1)
                self.orbit.target = self.orbit.target + scale * (-dx * right + dy * up)
            else:
                self.orbit.yaw -= ORBIT_RATE * dx
                self.orbit.pitch = float(np.clip(self.orbit.pitch + ORBIT_RATE * dy, -MAX_PITCH, MAX_PITCH))

        def on_mouse_scroll_event(self, x_offset, y_offset):
            self.orbit.distance *= ZOOM_STEP ** (-y_offset)

        # drawing

        def on_render(self, time_s, frame_time):
            if self.pending_keys:
                self.press(self.pending_keys.pop(0))
            w, h = self.wnd.buffer_size
            self.settings = replace(self.settings, width=max(w, 1), height=max(h, 1))
            start = time.perf_counter()
            self.renderer.draw(self.orbit.view(w / h), self.settings)
            self.ctx.finish()
            self.frame_ms = 1e3 * (time.perf_counter() - start)

            self.wnd.use()
            self.ctx.viewport = (0, 0, w, h)
            self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            self.renderer.color_texture.use(location=0)
            self.display["u_Display_image"] = 0
            self.display["u_Display_scale"] = float(2.0 ** self.options.exposure)
            self.display_vao.render(moderngl.TRIANGLES, vertices=3)
            band = int(TEXT_HEIGHT + 16)  # a dark strip under the text keeps it legible
            self.ctx.scissor = (0, h - band, w, band)
            self.ctx.clear(0.0, 0.0, 0.0, 1.0)
            self.ctx.scissor = None
            self.ctx.enable(moderngl.BLEND)
            self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            line = status_line(self.settings, self.scene.environment is not None, self.frame_ms)
            self.text.text = line
            # Shrink the glyphs when the window is too narrow for the line.
            size = min(TEXT_HEIGHT, (w - 16.0) / (len(line) * self.text._meta.char_aspect_wh))
            self.text.draw((8.0 + 0.5 * size * self.text._meta.char_aspect_wh, h - 8.0 - 0.5 * TEXT_HEIGHT), size=size)
            self.ctx.disable(moderngl.BLEND)

            if self.screenshot_requested:
                self.screenshot_requested = False
                self.screenshots += 1
                pixels = np.frombuffer(self.wnd.fbo.read(components=3, alignment=1), np.uint8).reshape(h, w, 3)[::-1]
                path = screenshot_path(Path(self.options.screenshot_dir), self.options.asset, self.settings)
                write_display_png(path, pixels)
                print(f"wrote {path}")
            self.frame += 1
            if self.options.frames is not None and self.frame >= self.options.frames:
                self.wnd.close()

        def on_close(self):
            self.renderer.release()

    return ViewerWindow
