"""``burnish validate``: the JSON schema, the spec's semantic rules, the loaders' own checks, and the report.

May import burnish.errors, burnish.schema, burnish.tools.json_limits, and burnish.scene for the loaders' checks (core, traps).
"""
