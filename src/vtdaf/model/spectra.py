"""Mean track-irregularity spectra by name: a registry, so that a new spectrum is one function and one
config value (``irregularity.spectrum``).

A spectrum here is piecewise power law, S̄(f) = A_i / f**alpha_i on segment i (paper Eq. 8), the form of
the Chinese high-speed spectra (TB/T 3352-2014, paper Table 3); :mod:`vtdaf.model.irregularity` evaluates
it (Eq. 7 scales it by λ), integrates it over a band in closed form and generates profiles from it.  How the
table is stated (one- or two-sided, mm² or m², mean or median) is the config's reading
(``irregularity.psd_sided``, ``psd_unit``, ``spectrum_statistic``), not the spectrum's.

To add one::

    @register_spectrum("my_line")
    def my_line() -> PowerLawSpectrum:
        \"\"\"Vertical profile of my line, fitted to its 2025 records.\"\"\"
        return PowerLawSpectrum(segments=((2.1e-4, 3.0), (1.5e-3, 2.2)), breakpoints_per_m=(0.05,),
                                source="track records of my line, 2025")

and set ``irregularity.spectrum: my_line`` in config.yaml.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from vtdaf import paper

__all__ = ["PowerLawSpectrum", "SPECTRA", "DEFAULT_SPECTRUM", "register_spectrum", "get_spectrum",
           "spectrum_names", "octave_bands_m"]


@dataclass(frozen=True)
class PowerLawSpectrum:
    """A piecewise power-law mean PSD of a track profile.

    Attributes
    ----------
    segments : tuple of (float, float)
        (A, alpha) per segment, S̄(f) = A / f**alpha with f in 1/m and A in the unit the config's
        ``irregularity.psd_unit`` names (mm² or m² per 1/m).
    breakpoints_per_m : tuple of float
        Segment i + 1 starts at ``breakpoints_per_m[i]`` [1/m]; one fewer than the segments.
    source : str
        Where the numbers come from.
    """

    segments: tuple
    breakpoints_per_m: tuple
    source: str = ""


#: Registered spectra: name -> function returning the :class:`PowerLawSpectrum`.
SPECTRA: dict[str, Callable[[], PowerLawSpectrum]] = {}


def register_spectrum(name: str):
    """Decorator: register a function returning a :class:`PowerLawSpectrum` under ``name``."""
    def wrap(fn):
        if name in SPECTRA:
            raise ValueError(f"a spectrum named {name!r} is registered already")
        SPECTRA[name] = fn
        return fn
    return wrap


def spectrum_names() -> tuple[str, ...]:
    """The names ``irregularity.spectrum`` accepts."""
    return tuple(SPECTRA)


def get_spectrum(name: str) -> PowerLawSpectrum:
    """The spectrum registered as ``name``; ValueError naming the registered ones otherwise."""
    if name not in SPECTRA:
        raise ValueError(f"unknown spectrum {name!r}; registered: {', '.join(SPECTRA)}")
    return SPECTRA[name]()


@register_spectrum("table3")
def table3() -> PowerLawSpectrum:
    """Mean PSD of the China HSR slab-track vertical profile: paper Table 3 (TB/T 3352-2014)."""
    return PowerLawSpectrum(segments=paper.TABLE3_SEGMENTS, breakpoints_per_m=paper.TABLE3_BREAKPOINTS_PER_M,
                            source="paper Table 3 (TB/T 3352-2014, China HSR ballastless track, vertical profile)")


#: The paper's spectrum, the default of ``irregularity.spectrum``.
DEFAULT_SPECTRUM = "table3"


def octave_bands_m(band_m: tuple[float, float]) -> list[tuple[float, float]]:
    """Octave bands of wavelength [m] from the band's short end up (short·2^k); the last one ends at the band's
    long end and is merged into its neighbour when it is shorter than half an octave."""
    import math

    short, long_ = band_m
    edges = [short]
    while edges[-1] * 2.0 < long_ * (1.0 - 1e-9):
        edges.append(edges[-1] * 2.0)
    if len(edges) > 1 and long_ / edges[-1] < math.sqrt(2.0):
        edges.pop()
    edges.append(long_)
    return list(zip(edges[:-1], edges[1:]))
