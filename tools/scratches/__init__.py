"""Scratch maps (``burnish scratches``): the pit generator, its rasterizer, and the PNG/EXR/sidecar files.

May import numpy, burnish.errors, burnish.outputs and the image codecs; nothing else of burnish.tools.
"""
