"""A measured two-track road profile (CSV columns: x, left, right, all in m)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.roughness.fields import check_patch_m, finite_number, left_track_mask


@dataclass(frozen=True, eq=False)
class MeasuredRoughness:
    """Left/right elevations (m) sampled at increasing x (m), linearly interpolated.

    The tracks lie at lane_center_m +/- track_m / 2 (y picks them as in ``Roughness``);
    ``patch_m`` > 0 averages the interpolated profile over a tyre patch of that length.
    Positions outside [x_m[0] + patch_m/2, x_m[-1] - patch_m/2] raise ValueError.
    """

    x_m: np.ndarray
    left_m: np.ndarray
    right_m: np.ndarray
    track_m: float = 1.8
    lane_center_m: float = 0.0
    patch_m: float = 0.0
    source: str = ""  # where the profile came from (field = file), named in errors
    _integrals: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        arrays = [np.asarray(getattr(self, name), dtype=float) for name in ("x_m", "left_m", "right_m")]
        x, left, right = arrays
        if x.ndim != 1 or x.size < 2 or left.shape != x.shape or right.shape != x.shape:
            raise InputError(
                f"x_m, left_m, right_m must be 1-D of one length >= 2, got {x.shape}, {left.shape}, {right.shape}"
            )
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise InputError("x_m, left_m and right_m must be finite (no NaN or inf)")
        if np.any(np.diff(x) <= 0.0):
            i = int(np.argmax(np.diff(x) <= 0.0))
            raise InputError(f"x_m must increase strictly: x[{i}]={x[i]} m, x[{i + 1}]={x[i + 1]} m")
        for name, value in zip(("x_m", "left_m", "right_m"), arrays):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "track_m", finite_number("track_m", self.track_m, positive=True))
        object.__setattr__(self, "lane_center_m", finite_number("lane_center_m", self.lane_center_m))
        object.__setattr__(self, "patch_m", check_patch_m("patch_m", self.patch_m))
        if self.patch_m >= x[-1] - x[0]:
            raise InputError(f"patch_m={self.patch_m} m must be shorter than the record ({x[-1] - x[0]} m)")
        dx = np.diff(x)
        cumulative = [np.concatenate([[0.0], np.cumsum(0.5 * dx * (r[1:] + r[:-1]))]) for r in (left, right)]
        object.__setattr__(self, "_integrals", tuple(cumulative))

    @classmethod
    def from_csv(cls, path, field: str = "roughness.profile_csv", **kwargs) -> MeasuredRoughness:
        """Read a CSV file with columns x, left, right (m); one header line is skipped.

        A missing, empty or unreadable file, or one that is not such a table, is an
        InputError naming ``field`` (the case field that gave the path) and the file."""
        path = validate.existing_file(field, path)
        where = f"{field} = {str(path)!r}"
        try:
            with path.open() as handle:
                first = handle.readline()
            try:
                [float(v) for v in first.split(",")]
                skip = 0
            except ValueError:
                skip = 1
            data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
        except (ValueError, UnicodeDecodeError) as exc:
            raise InputError(
                f"{where}: not a CSV table of numbers with columns x, left, right (m) and at most "
                f"one header line ({exc})"
            ) from None
        except OSError as exc:
            raise InputError(f"{where}: the file cannot be read ({exc.strerror or exc})") from None
        if data.shape[0] == 0:
            raise InputError(f"{where}: no data rows; expected columns x, left, right (m)")
        if data.shape[1] != 3:
            raise InputError(f"{where}: expected 3 columns (x, left, right) in m, found {data.shape[1]}")
        try:
            return cls(data[:, 0], data[:, 1], data[:, 2], **{"source": where, **kwargs})
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None

    def _check_range(self, x: np.ndarray) -> None:
        lo, hi = self.x_m[0] + 0.5 * self.patch_m, self.x_m[-1] - 0.5 * self.patch_m
        if x.size and (x.min() < lo or x.max() > hi):
            bad = x.min() if x.min() < lo else x.max()
            where = f"{self.source}: " if self.source else ""
            raise InputError(
                f"{where}x = {bad} m is outside the measured record [{lo}, {hi}] m (x_m[0] + "
                "patch_m/2 to x_m[-1] - patch_m/2); the profile must cover every wheel position, "
                "from the approach to the end of the run"
            )

    def _integral(self, x: np.ndarray, track: int) -> np.ndarray:
        """Integral of the interpolated track from x_m[0] to x (m^2)."""
        xs, r = self.x_m, (self.left_m, self.right_m)[track]
        i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
        rx = np.interp(x, xs, r)
        return self._integrals[track][i] + 0.5 * (x - xs[i]) * (r[i] + rx)

    def _track(self, x: np.ndarray, track: int, derivative: bool) -> np.ndarray:
        r = (self.left_m, self.right_m)[track]
        b = self.patch_m
        if b > 0.0:
            if derivative:
                return (np.interp(x + 0.5 * b, self.x_m, r) - np.interp(x - 0.5 * b, self.x_m, r)) / b
            return (self._integral(x + 0.5 * b, track) - self._integral(x - 0.5 * b, track)) / b
        if derivative:
            i = np.clip(np.searchsorted(self.x_m, x, side="right") - 1, 0, self.x_m.size - 2)
            return (r[i + 1] - r[i]) / (self.x_m[i + 1] - self.x_m[i])
        return np.interp(x, self.x_m, r)

    def _evaluate(self, x_m, y_m, derivative: bool) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        self._check_range(x)
        on_left = left_track_mask(y, self.lane_center_m, self.track_m)
        out = np.empty(x.shape)
        out[on_left] = self._track(x[on_left], 0, derivative)
        out[~on_left] = self._track(x[~on_left], 1, derivative)
        return out

    def profile(self, x_m, y_m) -> np.ndarray:
        """Elevation (m) at x_m (m) on the track that y_m (m) picks (y >= centre: left)."""
        return self._evaluate(x_m, y_m, derivative=False)

    def slope(self, x_m, y_m) -> np.ndarray:
        """dr/dx (m/m) of ``profile`` at (x_m, y_m)."""
        return self._evaluate(x_m, y_m, derivative=True)

    def track_profiles(self, x_m) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) elevations (m) at x_m (m)."""
        half = 0.5 * self.track_m
        return (self.profile(x_m, self.lane_center_m + half), self.profile(x_m, self.lane_center_m - half))

    def psd(self, n_cpm) -> np.ndarray:
        """Welch estimate (m^3) of the tracks' mean PSD, linearly interpolated at n_cpm.

        The record is resampled at its median spacing; Hann segments of 1/4 the record,
        half overlap.  Frequencies outside the estimate's range give 0.
        """
        from scipy.signal import welch

        dx = float(np.median(np.diff(self.x_m)))
        count = int((self.x_m[-1] - self.x_m[0]) / dx) + 1
        x = self.x_m[0] + dx * np.arange(count)
        x = x[x <= self.x_m[-1] - 0.5 * self.patch_m]
        x = x[x >= self.x_m[0] + 0.5 * self.patch_m]
        left, right = self.track_profiles(x)
        segment = max(8, x.size // 4)
        freq, p_left = welch(left, fs=1.0 / dx, nperseg=segment)
        _, p_right = welch(right, fs=1.0 / dx, nperseg=segment)
        return np.interp(np.asarray(n_cpm, dtype=float), freq, 0.5 * (p_left + p_right), left=0.0, right=0.0)

    def plot(self, x_m=None, *, ax=None, path=None, title: str | None = None):
        """Left/right profiles (mm) against x (m); saves to ``path`` when given."""
        from tivbi.roughness.plot import plot_tracks

        if x_m is None:
            x_m = np.linspace(self.x_m[0] + 0.5 * self.patch_m, self.x_m[-1] - 0.5 * self.patch_m, 2001)
        return plot_tracks(self, x_m, ax=ax, path=path, title=title)
