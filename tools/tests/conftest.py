"""Fixtures shared by the tools tests."""

import pytest


@pytest.fixture
def png_disk_full(monkeypatch):
    """OpenImageIO's PNG output as on a full disk: the file is begun (a PNG signature and a few
    bytes), then writing the pixels fails with "No space left on device"."""
    import OpenImageIO as oiio

    from burnish import png

    class DiskFull:
        def open(self, name, spec):
            with open(name, "wb") as file:
                file.write(png.PNG_SIGNATURE + b"partial")
            return True

        def write_image(self, pixels):
            return False

        def geterror(self):
            return "No space left on device"

        def close(self):
            pass

    monkeypatch.setattr(oiio.ImageOutput, "create", staticmethod(lambda *args: DiskFull()))
