"""Shared fixtures of the viewer tests: one headless OpenGL context for the whole session.

The tests need GL and must not skip where it is missing (CI installs Mesa's llvmpipe): a missing
EGL driver is a failure with the reason in the message.
"""

from pathlib import Path

import pytest

TEST_SHADERS = Path(__file__).resolve().parent / "shaders"


@pytest.fixture(scope="session")
def gl():
    """A standalone EGL context (llvmpipe in CI), created once."""
    import moderngl

    try:
        context = moderngl.create_context(standalone=True, backend="egl", require=410)
    except Exception as error:  # noqa: BLE001 - turn any driver failure into a clear test failure
        pytest.fail(f"no OpenGL 4.1 context through EGL (install Mesa: libegl-mesa0 libgl1-mesa-dri): {error}")
    yield context
    context.release()


@pytest.fixture
def ctx(gl):
    """The session context with default state, reset after each test (as moderngl's own tests do)."""
    import moderngl

    yield gl
    gl.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    gl.front_face = "ccw"
    gl.clear_samplers()   # a bound sampler object would override the next test's texture parameters
    error = gl.error  # reading the flag also clears it for the next test
    assert error == "GL_NO_ERROR", f"the test left a GL error: {error}"
