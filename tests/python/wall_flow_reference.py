"""An independent numpy analysis of a wall-driven flow dump (LAMMPS/LIGGGHTS text,
`dump custom` with id type x y z ix iy iz vx vy vz, orthogonal box, flow along x,
walls along z; ITEM: UNITS and ITEM: TIME, where present, are skipped: times are step * dt). It shares no code with grantraj: it parses the text itself.

  U(z)  the time-averaged measured velocity profile: the mean v of all selected grains
        in bins of width `bin_width` along z over the whole run, linearly interpolated
        between bin centres (np.interp), continued linearly beyond the outer two;
  u     x_u(t) - x_u(0) - sum over frame intervals of (U(z_a) + U(z_b))/2 dt (the mean
        flow integrated along each grain's path, trapezoid), then the mass-weighted
        centre-of-mass drift of all selected grains removed;
  D_ii  the MSD over all origins of the grains whose first-frame z lies in the bulk
        region, fitted by least squares against lag time over the lag window, / 2;
  var   the variance of dv = v - U(z) over the grains inside the region in each frame.
"""
import gzip

import numpy as np


def read_dump(path):
    """Frames of a text dump: a list of (step, bounds [3][2], columns dict of arrays, sorted by id)."""
    opener = gzip.open if open(path, "rb").read(2) == b"\x1f\x8b" else open
    with opener(path, "rt") as f:
        lines = f.read().split("\n")
    frames, i = [], 0
    while i < len(lines) and (lines[i] in ("ITEM: UNITS", "ITEM: TIME") or lines[i].startswith("ITEM: TIMESTEP")):
        if lines[i] in ("ITEM: UNITS", "ITEM: TIME"):  # LAMMPS's dump_modify units/time: skipped
            i += 2
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        assert lines[i + 4].startswith("ITEM: BOX BOUNDS"), lines[i + 4]
        bounds = np.array([[float(v) for v in lines[i + 5 + k].split()[:2]] for k in range(3)])
        assert len(lines[i + 5].split()) == 2, "a tilted box: not a wall-driven flow"
        names = lines[i + 8].split()[2:]
        table = np.array([row.split() for row in lines[i + 9:i + 9 + n]], dtype=float)
        cols = {name: table[:, k] for k, name in enumerate(names)}
        order = np.argsort(cols["id"], kind="stable")
        frames.append((step, bounds, {k: v[order] for k, v in cols.items()}))
        i += 9 + n
    return frames


class WallFlow:
    """The arrays of the grains of `types` over the frames, in SI or whatever the dump's units."""

    def __init__(self, path, dt, types):
        frames = read_dump(path)
        keep = np.isin(frames[0][2]["type"], types)
        self.time = np.array([f[0] for f in frames], dtype=float) * dt
        self.bounds = frames[0][1]
        lengths = self.bounds[:, 1] - self.bounds[:, 0]
        self.x = np.stack([np.stack([f[2][c][keep] for c in "xyz"], axis=1) +
                           np.stack([f[2]["i" + c][keep] for c in "xyz"], axis=1) * lengths for f in frames])
        self.v = np.stack([np.stack([f[2]["v" + c][keep] for c in "xyz"], axis=1) for f in frames])
        self.mass = frames[0][2]["mass"][keep]
        self.diameter = 2 * frames[0][2]["radius"][keep]

    def profile(self, bin_width):
        """Bin centres and the time-averaged mean velocity [bins][3] (NaN in an empty bin)."""
        lo, hi = self.bounds[2]
        edges = np.linspace(lo, hi, max(1, int(round((hi - lo) / bin_width))) + 1)
        z, v = self.x[:, :, 2].ravel(), self.v.reshape(-1, 3)
        count = np.histogram(z, edges)[0]
        mean = np.stack([np.histogram(z, edges, weights=v[:, c])[0] for c in range(3)], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = mean / count[:, None]
        return 0.5 * (edges[1:] + edges[:-1]), mean

    def mean_flow_at(self, centres, mean, z):
        ok = np.isfinite(mean[:, 0])
        c, m = centres[ok], mean[ok]
        out = np.stack([np.interp(z, c, m[:, k]) for k in range(3)], axis=-1)
        for end, (a, b) in ((z < c[0], (0, 1)), (z > c[-1], (-2, -1))):  # the line through the outer two
            out[end] = m[a] + (z[end][:, None] - c[a]) * (m[b] - m[a]) / (c[b] - c[a])
        return out

    def displacement(self, bin_width):
        centres, mean = self.profile(bin_width)
        U = self.mean_flow_at(centres, mean, self.x[:, :, 2])             # [T][N][3]
        dt = np.diff(self.time)[:, None, None]
        advected = np.concatenate([np.zeros_like(U[:1]), np.cumsum(0.5 * (U[1:] + U[:-1]) * dt, axis=0)])
        u = self.x - self.x[:1] - advected
        drift = (u * self.mass[None, :, None]).sum(axis=1) / self.mass.sum()
        return u - drift[:, None, :]

    def diffusion(self, bin_width, region, lag_window):
        """D_xx, D_yy, D_zz over the lags (in frames) lag_window[0]..lag_window[1] inclusive."""
        u = self.displacement(bin_width)
        z0 = self.x[0, :, 2]
        bulk = (z0 >= region[0]) & (z0 <= region[1])
        u = u[:, bulk]
        lags = np.arange(lag_window[0], lag_window[1] + 1)
        msd = np.array([((u[m:] - u[:-m]) ** 2).mean(axis=(0, 1)) for m in lags])
        tau = lags * np.mean(np.diff(self.time))
        return np.array([np.polyfit(tau, msd[:, c], 1)[0] / 2 for c in range(3)]), int(bulk.sum())

    def variances(self, bin_width, region):
        centres, mean = self.profile(bin_width)
        dv = self.v - self.mean_flow_at(centres, mean, self.x[:, :, 2])
        inside = (self.x[:, :, 2] >= region[0]) & (self.x[:, :, 2] <= region[1])
        sample = dv[inside]
        return sample.var(axis=0)

    def bulk_slope(self, bin_width, region):
        """Least-squares d<v_x>/dz of the time-averaged profile over the bins inside the region."""
        centres, mean = self.profile(bin_width)
        ok = (centres >= region[0]) & (centres <= region[1]) & np.isfinite(mean[:, 0])
        return np.polyfit(centres[ok], mean[ok, 0], 1)[0]
