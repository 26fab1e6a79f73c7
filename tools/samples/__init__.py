"""The sample assets under ``samples/``: geometry, a glTF writer, environments, scratch maps, scenes.

``burnish samples build`` (:mod:`burnish.tools.samples.cli`) regenerates every file under
``samples/`` from the code here, deterministically: the same code gives the same bytes.

Modules
-------
geometry      UV sphere, plane, torus, lathe-revolved objects (kettle, bowl, knob), swept tubes;
              analytic tangents where the parametrization gives them
mikktspace    MikkTSpace tangents through glTF-Transform (a Node script in tools/node/)
gltf_writer   a minimal, deterministic glTF 2.0 writer (.gltf + .bin, or .glb)
materials     material objects with the extension and its core fallback (spec eq. (40))
environments  procedural equirectangular HDR environments (studio, outdoor, white) as EXR
textures      scratch maps (burnish scratches) and hand-made maps (constant Δ, invalid texels)
scenes/       the samples: paper figures, feature matrices, hard cases, invalid assets
catalog       what a sample is: its views, textures, USD twin; scenes.all_samples() lists them
build         writing samples/, ``--check`` against the committed files, the README tables
"""
