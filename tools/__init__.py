"""Authoring and checking tools, one room (sub-package) per concern over the shared scene model.

Each room's ``__init__`` says what it may import; tools/tests/test_import_graph.py keeps the
import graph free of circles.

=================== =======================================================================
``validate/``       ``burnish validate``: schema, the spec's rules, GLB/JSON reading, the report
``usd/``            the USD binding: shader node, glTF ⇄ USD conversion (``burnish convert``), stages
``scratches/``      ``burnish scratches``: the pit generator, its rasterizer, PNG/EXR/sidecar files
``material/``       ``burnish material`` and ``burnish tangents``: the extension on an existing asset
``samples/``        ``burnish samples``: the sample assets under samples/, built from code
``bench/``          ``burnish bench``: benchmarks that print figures
``cpp/``            the C++17 consumer (CMake; not a Python package)
``node/``           Node tools: the Khronos glTF validator and MikkTSpace through glTF-Transform
``fuzz*.py``        ``burnish bench fuzz`` and its regression corpus in tests/fuzz_regressions
``json_limits``     the nesting limit every JSON reader applies before parsing
``reproducibility`` the suite's CPU-independence pass (``python -m burnish.tools.reproducibility``)
=================== =======================================================================
"""
