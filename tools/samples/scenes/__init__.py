"""The samples themselves, one module per group: paper figures, feature matrices, hard cases, invalid assets.

May import the samples room's kit (catalog's types, geometry, materials, scene_kit, textures, gltf_writer); catalog lists them.
"""
