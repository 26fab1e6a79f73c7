"""``python -m burnish.viewer.tradeoff [options]``: the same as ``burnish bench tradeoff``."""

from .cli import main

raise SystemExit(main())
