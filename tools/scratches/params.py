"""What determines a scratch map: :class:`PitLayer` families of pits and the :class:`ScratchParams` of a map.

The generator (:mod:`~burnish.tools.scratches.generator`) makes presets and validates these; the
random draw (:mod:`~burnish.tools.scratches.pits`) reads them; the JSON sidecar records them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from burnish.errors import UsageError


@dataclass(frozen=True)
class PitLayer:
    """One family of pits. Ranges are (min, max), sampled uniformly.

    Attributes
    ----------
    count : number of pits.
    radius : r in texels, > 0; the half-width across the pit.
    stretch : s ≥ 1; the long semi-axis is s·r texels.
    orientation : ``"random"`` (θ uniform over 180°) or ``"directional"``
        (θ uniform in angle ± spread).
    angle : mean orientation, degrees CCW from +x (image right, +Y up); directional only.
    spread : half-width of the orientation range, degrees in [0, 90]; directional only.
    depth : relative depth d/r ≥ 0 (1 = hemisphere).
    """

    count: int
    radius: tuple[float, float]
    stretch: tuple[float, float] = (1.0, 1.0)
    orientation: str = "random"
    angle: float = 0.0
    spread: float = 0.0
    depth: tuple[float, float] = (0.5, 0.5)


@dataclass(frozen=True)
class ScratchParams:
    """Everything that determines a scratch map (recorded in the JSON sidecar)."""

    size: int
    seed: int
    layers: tuple[PitLayer, ...]
    preset: str | None = None

    @property
    def pit_count(self) -> int:
        return sum(layer.count for layer in self.layers)

    def to_json(self) -> dict:
        """A JSON-ready dict; :meth:`from_json` gives back an equal object."""
        return {"size": self.size, "seed": self.seed, "preset": self.preset,
                "layers": [asdict(layer) | {"radius": list(layer.radius), "stretch": list(layer.stretch),
                                            "depth": list(layer.depth)} for layer in self.layers]}

    @classmethod
    def from_json(cls, data: dict) -> "ScratchParams":
        try:
            layers = tuple(
                PitLayer(count=int(layer["count"]), radius=_pair(layer["radius"]),
                         stretch=_pair(layer["stretch"]), orientation=str(layer["orientation"]),
                         angle=float(layer["angle"]), spread=float(layer["spread"]),
                         depth=_pair(layer["depth"]))
                for layer in data["layers"])
            return cls(size=int(data["size"]), seed=int(data["seed"]), layers=layers,
                       preset=data.get("preset"))
        except (KeyError, TypeError, ValueError) as error:
            raise UsageError(f"scratch parameters: missing or malformed field ({error})") from None


def _pair(value) -> tuple[float, float]:
    lo, hi = value
    return float(lo), float(hi)
