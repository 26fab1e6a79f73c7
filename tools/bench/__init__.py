"""``burnish bench``: benchmarks that print figures (scratch maps, PNG, viewer, fuzzing, the C++ consumer).

May import any room, since it measures them; nothing imports it but burnish.cli.
"""
