"""``burnish bench tradeoff``: the viewer's frame time against its error, per setting and scene.

For a fixed set of scenes (each a conformance case: asset, camera, size, anti-aliasing,
environment), every viewer setting that trades speed for accuracy is rendered and measured in
the same run. Settings: environment sampling (filtered importance sampling of the lobe at 4 …
1024 samples and its LOD bias, unfiltered, and MIS of lobe and map), technique none / normal-map
/ mdf, the smooth warp's normative eq. (5) against 1, 2, 3, 12 Newton steps of the exact inverse,
the energy-conserving flag, the three distributions (punctual scene) and Gouraud shading.
Measured:

- **frame time**: the wall clock around ``Renderer.draw`` + ``ctx.finish()``, frames of all the
  scene's settings interleaved (one of each per round, after a warm-up round that compiles the
  programs), reported as the median with the 25th–75th percentile spread;
- **error** against a converged image of the CPU reference renderer (float64, spec §6): mean
  FLIP (HDR, the conformance suite's pinned parameters), the relative L1 of radiance over the lit
  interior pixels (Σ|c − r| / Σ r) and the energy error over the same pixels ((Σc − Σr) / Σr).

The reference of a Monte Carlo scene is the mean of two renders with different seeds; their
difference measures its own noise, which must stay under a quarter of the smallest error reported
for the scene (checked and printed). Settings that change the model rather than the estimator
(technique, energy flag, the exact smooth inverse, Gouraud) are judged against the same
normative reference: their error is how far the shortcut departs from the spec's image. A
distribution setting re-materials the scene (AS exponents matched to Ward/GGX widths at half
maximum, samples/README) and is judged against its own reference.

The results go to ``OUT/results.json`` and the report ``OUT/report.html``; references are cached
in ``OUT/references`` (keyed by the reference code's hash and the scene).

Modules: :mod:`.scenes` (the fixed scenes and the settings swept), :mod:`.measure` (references,
errors, interleaved timing, the Pareto front), :mod:`.report` (plots and HTML), :mod:`.fig11`
(the paper's Fig. 11), :mod:`.pyrender_anchor` (the outside anchor), :mod:`.env_cases` (``burnish
bench envcases``: the default setting on every environment case), :mod:`.minification` (scratches
at 1 … 32 texels per pixel, ``--minification``), :mod:`.footprint_models` (``python -m
burnish.viewer.tradeoff.footprint_models``: the far field's models on the reference renderer's own
rays) and :mod:`.cli` (the commands).
"""
