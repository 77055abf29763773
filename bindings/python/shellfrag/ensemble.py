"""Realizations at several control values (E0, P0, p, ...), reduced by the C statistics.

The C library has no ensemble handle: a sweep is a loop over simulations, so this small
accumulator keeps each realization's order parameters and fragment masses and hands them
to sf_stats (group means, pooled histograms, critical-point fits)."""
import math

from . import stats

QUANTITIES = ("mmax_frac", "m2nd_frac", "mavg", "mavg_with_largest", "n_fragments", "dust_mass_frac")


class Ensemble:
    """ens = Ensemble(include_largest=False, dust_mass=0); ens.add(E0, fragments) for each
    realization; then ens.means(), ens.histogram(E0), ens.critical("mmax_frac")."""

    def __init__(self, include_largest=False, dust_mass=0.0):
        self.include_largest = include_largest
        self.dust_mass = dust_mass
        self._control, self._rows, self._masses = [], [], []

    def add(self, control, fragments):
        """One realization: a Fragments object or a sequence of fragment masses. Returns
        its summary dict."""
        masses = fragments.masses if hasattr(fragments, "masses") else fragments
        masses = [float(m) for m in (masses.tolist() if hasattr(masses, "tolist") else masses)]
        s = stats.mass_summary(masses, self.include_largest, self.dust_mass)
        self._control.append(float(control))
        self._rows.append([float(s[q]) for q in QUANTITIES])
        self._masses.append(masses)
        return s

    def __len__(self):
        return len(self._control)

    def controls(self):
        return sorted(set(self._control))

    def means(self):
        """Per control value: {"control", "n", q: mean, q + "_err": standard error} for
        each quantity in QUANTITIES, in increasing control."""
        out = []
        for g in stats.group_means(self._control, self._rows):
            d = {"control": g["control"], "n": g["n"]}
            for j, q in enumerate(QUANTITIES):
                d[q], d[q + "_err"] = g["mean"][j], g["err"][j]
            out.append(d)
        return out

    def masses(self, control):
        """Fragment masses of every realization at `control`, pooled."""
        pooled = []
        for c, m in zip(self._control, self._masses):
            if c == control:
                pooled.extend(m)
        return pooled

    def histogram(self, control, **hist):
        """F(m) pooled over the realizations at `control` (densities per realization)."""
        n = sum(1 for c in self._control if c == control)
        if n == 0:
            raise KeyError("no realization at control value %r" % (control,))
        hist.setdefault("n_realizations", float(n))
        return stats.histogram(self.masses(control), **hist)

    def critical(self, quantity, side="above", select=None, **options):
        """fit_critical() of the mean of `quantity` against the control value, weighted by
        the standard errors when all are positive. select(control) -> bool picks points."""
        xs, ys, ss = [], [], []
        for d in self.means():
            if select is not None and not select(d["control"]):
                continue
            if d[quantity] > 0 and not math.isnan(d[quantity]):
                xs.append(d["control"])
                ys.append(d[quantity])
                ss.append(d[quantity + "_err"])
        sigma = ss if all(s > 0 for s in ss) else None
        return stats.fit_critical(xs, ys, sigma, side=side, **options)
