"""The USD binding: the extension's shader node, conversion glTF ↔ USD, stage validation, Sdr registration.

May import burnish.errors/outputs, burnish.scene, burnish.schema and burnish.tools.validate; usd-core only inside functions.
"""
