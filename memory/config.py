"""One configuration for the spatio-semantic memory, with the paper's defaults (DREAM Sec. III-A, III-B).

`MemoryConfig()` is the DREAM memory with RMP; `MemoryConfig.preset("dynamem")` is the same voxel memory without
RMP (every observation, image and feature kept, no pruning, no reintegration on pose-graph updates): the paper's
baseline, so that both run side by side on the same input.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

PresetName = Literal["dream", "dynamem"]
PRESETS: tuple[str, ...] = ("dream", "dynamem")
PRESET_POLICY_FIELDS = ("rmp", "prune", "retain_all_features", "retain_all_images", "retain_old_depth")
"""The fields a preset decides: the memory's policy, not its geometry."""


class MemoryConfigError(ValueError):
    """A configuration value is out of range or a preset name is unknown."""


@dataclass(frozen=True)
class MemoryConfig:
    """Every parameter of the memory, with the paper's values as defaults.

    Attributes:
        voxel_size: edge of a voxel in metres (0.05 in the paper).
        max_depth: depth beyond which pixels are ignored, for adding and for removal (3 m).
        removal_epsilon: ε of Eq. (2): a voxel at depth d projecting onto pixel (h, w) is removed when
            0 < d < min(max_depth, D[h, w] + ε). Negative keeps voxels within |ε| in front of the observed surface
            (a surface voxel's centre of mass lies up to half a voxel diagonal from the measured depth).
        depth_stride: pixels used when adding are every `depth_stride`-th row and column (3: 214 x 160 points of a
            640 x 480 frame; a 5 cm voxel at 3 m still spans ~10 px, so every voxel face in view gets samples);
            removal always uses the full depth image. Stored depth images are kept at this stride too.
        tau_trans: RMP translational inconsistency threshold in metres (0.1).
        tau_rot_deg: RMP rotational inconsistency threshold in degrees (5).
        w_sm: short-term window, in keyframes (50).
        w_rt: real-time window, in keyframes for RMP and in observations for feature retention (10).
        rho_l: fraction of inconsistent keyframes above which global reintegration runs (2/3).
        rho_m: fraction of inconsistent keyframes in the short-term window for regional reintegration (1/3).
        l_mc: memory capacity: the most observations kept (500).
        l_k: the most keyframes kept (100).
        rmp: whether pose-graph updates reintegrate (DREAM) or are only recorded (DynaMem).
        prune: whether the observation history is bounded by `l_mc` and `l_k`.
        retain_all_features: keep the feature map of every observation (DynaMem) instead of only keyframes' and the
            last `w_rt` observations'.
        retain_all_images: keep the colour image of every observation; when False, older non-keyframes drop it.
        retain_old_depth: keep the strided depth image of older non-keyframes (bounded by `l_mc` like the rest of
            the history), so that RMP rebuilds them at their corrected pose; when False they keep only their pose,
            intrinsics and time, and a refresh can only move the keyframes' own points.
        feature_dim: length of a semantic feature (1152 for SigLIP so400m).
        feature_dtype: storage type of voxel and observation features ("float16" or "float32").
        jpeg_quality: quality of the stored colour JPEGs.
        ground_threshold: height above the floor under which a voxel counts as navigable floor (0.2 m).
        up: the world's up direction (unit vector); the 2D maps are taken perpendicular to it.
        floor_height: the floor's height along `up`; None estimates it as a low percentile of the voxel heights.
        map_cell_size: cell edge of the 2D maps in metres.
        beta_t, mu_t: recency map V_T = σ(β_T (T* − μ_T)) parameters (T* in seconds).
        beta_s, mu_s: semantic map V_S = σ(β_S (S* − μ_S)) parameters.
    """

    voxel_size: float = 0.05
    max_depth: float = 3.0
    removal_epsilon: float = -0.05
    depth_stride: int = 3
    tau_trans: float = 0.1
    tau_rot_deg: float = 5.0
    w_sm: int = 50
    w_rt: int = 10
    rho_l: float = 2.0 / 3.0
    rho_m: float = 1.0 / 3.0
    l_mc: int = 500
    l_k: int = 100
    rmp: bool = True
    prune: bool = True
    retain_all_features: bool = False
    retain_all_images: bool = False
    retain_old_depth: bool = True
    feature_dim: int = 1152
    feature_dtype: str = "float16"
    jpeg_quality: int = 90
    ground_threshold: float = 0.2
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    floor_height: float | None = None
    map_cell_size: float = 0.1
    beta_t: float = 0.1
    mu_t: float = 30.0
    beta_s: float = 20.0
    mu_s: float = 0.1

    def __post_init__(self) -> None:
        positive = {
            "voxel_size": self.voxel_size,
            "max_depth": self.max_depth,
            "tau_trans": self.tau_trans,
            "tau_rot_deg": self.tau_rot_deg,
            "map_cell_size": self.map_cell_size,
        }
        for name, value in positive.items():
            if not value > 0:
                raise MemoryConfigError(f"MemoryConfig.{name} is {value}; expected a positive number")
        counts = {
            "depth_stride": self.depth_stride,
            "w_sm": self.w_sm,
            "w_rt": self.w_rt,
            "l_mc": self.l_mc,
            "l_k": self.l_k,
            "feature_dim": self.feature_dim,
        }
        for name, count in counts.items():
            if not (isinstance(count, int) and count >= 1):
                raise MemoryConfigError(f"MemoryConfig.{name} is {count!r}; expected an integer of at least 1")
        for name, frac in (("rho_l", self.rho_l), ("rho_m", self.rho_m)):
            if not 0.0 <= frac <= 1.0:
                raise MemoryConfigError(f"MemoryConfig.{name} is {frac}; expected a fraction in [0, 1]")
        if self.feature_dtype not in ("float16", "float32"):
            raise MemoryConfigError(
                f"MemoryConfig.feature_dtype is {self.feature_dtype!r}; expected 'float16' or 'float32'"
            )
        norm = sum(c * c for c in self.up) ** 0.5
        if abs(norm - 1.0) > 1e-3:
            raise MemoryConfigError(f"MemoryConfig.up is {self.up}; expected a unit vector")

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> MemoryConfig:
        """The named preset, with optional field overrides.

        Args:
            name: "dream" (RMP on, bounded history) or "dynamem" (no RMP: no pruning, every observation, image and
                feature kept, no reintegration on pose-graph updates).
            overrides: fields to change, e.g. `up=(0.0, -1.0, 0.0)`.

        Raises:
            MemoryConfigError: for an unknown preset name or an invalid override.
        """
        if name == "dream":
            base = cls()
        elif name == "dynamem":
            base = cls(rmp=False, prune=False, retain_all_features=True, retain_all_images=True, retain_old_depth=True)
        else:
            raise MemoryConfigError(f"unknown memory preset {name!r}; expected one of {', '.join(PRESETS)}")
        try:
            return dataclasses.replace(base, **overrides)
        except TypeError as exc:
            raise MemoryConfigError(
                f"invalid MemoryConfig override: {exc}; expected field names of MemoryConfig"
            ) from exc

    def with_preset(self, name: str) -> MemoryConfig:
        """This configuration with a preset's memory policy (RMP, pruning, what is retained); every other field,
        such as the voxel size or the depth range from a configuration file, stays.

        Args:
            name: "dream" or "dynamem" (see `preset`).

        Raises:
            MemoryConfigError: for an unknown preset name.
        """
        policy = MemoryConfig.preset(name)
        return dataclasses.replace(self, **{f: getattr(policy, f) for f in PRESET_POLICY_FIELDS})

    def to_dict(self) -> dict[str, Any]:
        """The configuration as plain JSON-able values."""
        data = dataclasses.asdict(self)
        data["up"] = list(self.up)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> MemoryConfig:
        """Rebuild a configuration written by `to_dict` (unknown keys are an error)."""
        values = dict(data)
        if "up" in values:
            values["up"] = tuple(float(c) for c in values["up"])
        try:
            return cls(**values)
        except TypeError as exc:
            raise MemoryConfigError(f"invalid MemoryConfig data: {exc}; expected field names of MemoryConfig") from exc
