"""`burnish samples render` (the demo's gallery) renders real sample views through the viewer."""

import numpy as np

from burnish.tools.samples.gallery import TECHNIQUES, render_gallery


def test_gallery_renders_both_techniques_and_a_page(tmp_path):
    import OpenImageIO as oiio

    count, _ = render_gallery(tmp_path, only=["fig05-fig09-illusory-bumps"], size_scale=0.25, progress=False)
    assert count == 1
    page = (tmp_path / "index.html").read_text()
    (view,) = {p.name[:-len("-mdf.png")] for p in tmp_path.glob("*-mdf.png")}
    # an index entry linking to the view, both images labelled, each opening enlarged on a click
    assert f'<a href="#{view}">fig05-fig09-illusory-bumps</a>' in page and f'<section id="{view}">' in page
    for technique, label in (("normal-map", "naive normal mapping"), ("mdf", "MDF deformation")):
        assert (f'<a href="#{view}-{technique}"><img src="{view}-{technique}.png" alt="{label}"></a>'
                f'<span class=label>{label}</span>') in page
        assert f'<a class=zoom id="{view}-{technique}" href="#{view}"><img src="{view}-{technique}.png"' in page
    images = {}
    for technique in TECHNIQUES:
        (path,) = tmp_path.glob(f"*-{technique}.png")
        images[technique] = oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)
        assert images[technique].max() > 0.2, f"{technique} render is blank"
    # the paper's point: naive normal mapping and MDF deformation differ on scratched anisotropic metal
    assert np.abs(images["mdf"] - images["normal-map"]).mean() > 1e-3
