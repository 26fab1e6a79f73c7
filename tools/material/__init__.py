"""``burnish material``: add or edit the extension on glTF materials, and import meshes as glTF assets.

May import burnish.scene, burnish.tools.validate, burnish.tools.scratches and the samples' glTF writer and MikkTSpace.
"""
