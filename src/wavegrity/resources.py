"""Resources estimated before they are spent: memory and step counts of a request.

A command that would allocate more memory than the machine has, or integrate
an absurd number of steps, is refused *before* it allocates anything, with the
estimate and how to reduce it (:class:`~wavegrity.errors.InputError`, so the
CLI prints one line and exits with 2).

The estimates are upper bounds of the same order as what the code allocates
(measured 2026-12-14 against ``simulate`` and ``spectrum``): a run stores
about :data:`DOUBLES_PER_SAMPLE` float64 values per output sample and
configuration (the kernel's buffer, then the Dataset's series); an irregular
sea tabulates its forcing (:data:`DOUBLES_PER_FORCING_STEP` values per
integrator step and configuration) and costs n_frequencies cosines per step;
a spectrum holds :data:`DOUBLES_PER_FREQUENCY` arrays of its grid.

Limits: the memory available to this process (``MemAvailable`` of
/proc/meminfo, and the address-space limit ``RLIMIT_AS`` if one is set), times
:data:`MEMORY_FRACTION`; :data:`MAX_STEPS` integrator steps (over all
configurations) and :data:`MAX_SYNTHESIS` cosine evaluations. The environment
variables ``WAVEGRITY_MEMORY_LIMIT`` [bytes], ``WAVEGRITY_MAX_STEPS`` override
them. The dynamics call :func:`check_run` (or :func:`check_case`) with their
own counts.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .errors import InputError

__all__ = [
    "RunEstimate",
    "available_memory",
    "memory_limit",
    "estimate_run",
    "check_run",
    "check_case",
    "check_spectrum",
    "format_bytes",
    "DOUBLES_PER_SAMPLE",
    "DOUBLES_PER_FORCING_STEP",
    "DOUBLES_PER_FREQUENCY",
    "MEMORY_FRACTION",
    "MAX_STEPS",
    "MAX_STEPS_PER_RUN",
    "MAX_SYNTHESIS",
]

#: float64 values stored per output sample and configuration (kernel buffer + Dataset series).
DOUBLES_PER_SAMPLE = 64
#: float64 values of an irregular sea's forcing per component and configuration: the kernel
#: evaluates the harmonic components at the stage times, it tabulates no history.
DOUBLES_PER_FORCING_STEP = 9
#: float64 values a batch keeps per wave period and configuration instead of series (energies,
#: their error sums, period statistics).
DOUBLES_PER_PERIOD = 32
#: float64 arrays of a spectrum's frequency grid (frequency, density, group velocity, bins, products).
DOUBLES_PER_FREQUENCY = 12
#: Share of the available memory one request may take.
MEMORY_FRACTION = 0.7
#: Integrator steps (all configurations together) above which a request is refused (~hours of CPU).
MAX_STEPS = 2e10
#: Integrator steps of one configuration above which it is refused: a single configuration is one
#: compiled call, which Ctrl-C cannot stop before it ends (~7 min of CPU at 0.4 µs a step).
MAX_STEPS_PER_RUN = 1e9
#: Cosine evaluations of an irregular sea's synthesis (components × steps × configurations).
MAX_SYNTHESIS = 5e10


def format_bytes(n: float) -> str:
    """``n`` bytes as '1.6 TB' (decimal prefixes)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} PB"  # pragma: no cover


def available_memory() -> float:
    """Memory this process may still allocate [bytes]: MemAvailable, bounded by RLIMIT_AS if set."""
    avail = math.inf
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = float(line.split()[1]) * 1024.0
                    break
    except OSError:
        pass
    if not math.isfinite(avail):
        try:
            avail = float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            avail = 8e9
    try:
        import resource  # POSIX only: imported here so that the module loads on every platform

        soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
        if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
            avail = min(avail, float(soft))
    except (ImportError, ValueError, OSError):
        pass
    return avail


def _env_number(name: str, what: str) -> float | None:
    """The number in the environment variable ``name`` (None when unset or empty); InputError naming it otherwise."""
    env = os.environ.get(name)
    if not env:
        return None
    try:
        return float(env)
    except ValueError:
        raise InputError(f"{name} must be {what}, got {env!r}") from None


def memory_limit() -> float:
    """Largest allocation one request may make [bytes] (``WAVEGRITY_MEMORY_LIMIT`` overrides)."""
    env = _env_number("WAVEGRITY_MEMORY_LIMIT", "a number of bytes")
    return env if env is not None else MEMORY_FRACTION * available_memory()


def _max_steps() -> float:
    env = _env_number("WAVEGRITY_MAX_STEPS", "a number")
    return env if env is not None else MAX_STEPS


@dataclass(frozen=True)
class RunEstimate:
    """What a run or a batch of runs will spend: ``memory`` [bytes], integrator ``steps``, ``samples``
    stored per configuration, cosine evaluations of the irregular ``synthesis``."""

    memory: float
    steps: float
    samples: float
    synthesis: float
    n_configs: int
    n_frequencies: int = 0

    def describe(self) -> str:
        per = f" per configuration, {self.n_configs} configurations" if self.n_configs != 1 else ""
        sea = f", an irregular sea of {self.n_frequencies} components" if self.n_frequencies else ""
        return f"about {format_bytes(self.memory)} of memory ({self.samples:.3g} stored samples{per}{sea}) and {self.steps:.3g} integrator steps"


def estimate_run(
    duration: float,
    time_step: float,
    output_interval: float,
    n_configs: int = 1,
    n_frequencies: int = 0,
    stored: bool = True,
    period: float | None = None,
) -> RunEstimate:
    """Estimate the memory [bytes] and steps of ``n_configs`` runs of ``duration`` [s].

    ``time_step`` [s] the integrator's (output) step, ``output_interval`` [s] the stored spacing,
    ``n_frequencies`` the components of an irregular sea (0: regular). ``stored``: the series are
    kept (a single run); a batch (``stored=False``) keeps per wave period (``period`` [s], default
    ``20 time_step``) statistics only. Computed in floating point: no overflow for any finite
    positive input.
    """
    duration, time_step, output_interval = float(duration), float(time_step), float(output_interval)
    steps_per_run = duration / time_step + 1.0
    samples = duration / max(output_interval, time_step) + 1.0
    n = float(max(int(n_configs), 1))
    if stored:
        memory = 8.0 * n * samples * DOUBLES_PER_SAMPLE
    else:
        memory = 8.0 * n * (duration / float(period or 20.0 * time_step) + 2.0) * DOUBLES_PER_PERIOD
    synthesis = 0.0
    if n_frequencies:
        memory += 8.0 * float(n_frequencies) * n * DOUBLES_PER_FORCING_STEP
        synthesis = float(n_frequencies) * steps_per_run * n
    return RunEstimate(
        memory=memory,
        steps=steps_per_run * n,
        samples=samples,
        synthesis=synthesis,
        n_configs=int(n),
        n_frequencies=int(n_frequencies),
    )


def check_run(estimate: RunEstimate, what: str = "this run") -> RunEstimate:
    """Refuse (InputError) a run whose estimate exceeds the machine, with the estimate and the remedies."""
    limit = memory_limit()
    advice = "reduce simulation.duration (--duration), raise simulation.output_interval"
    if estimate.n_configs > 1:
        advice += ", sweep fewer configurations or split them into chunks (wavegrity study)"
    if estimate.n_frequencies:
        advice += ", reduce wave.n_frequencies"
    if estimate.memory > limit:
        raise InputError(
            f"{what} would need {estimate.describe()}, more than the {format_bytes(limit)} this process may use; {advice}"
        )
    max_steps = _max_steps()
    if estimate.steps > max_steps:
        raise InputError(
            f"{what} would need {estimate.describe()}, more than the {max_steps:.3g} steps allowed (WAVEGRITY_MAX_STEPS); {advice.replace(', raise simulation.output_interval', ', raise simulation.time_step')}"
        )
    per_run = estimate.steps / max(estimate.n_configs, 1)
    if per_run > min(MAX_STEPS_PER_RUN, max_steps):
        raise InputError(
            f"{what} would need {per_run:.3g} integrator steps in one configuration, more than the {MAX_STEPS_PER_RUN:.3g} "
            "one uninterruptible compiled call may take; raise simulation.time_step (the step control takes shorter "
            "substeps where it must) or reduce simulation.duration (--duration)"
        )
    if estimate.synthesis > MAX_SYNTHESIS:
        raise InputError(
            f"{what} would need {estimate.synthesis:.3g} cosine evaluations to synthesise the irregular sea (wave.n_frequencies × steps × configurations), more than {MAX_SYNTHESIS:.3g}; reduce wave.n_frequencies or simulation.duration"
        )
    return estimate


def check_case(case, n_configs: int = 1, what: str | None = None, stored: bool | None = None) -> RunEstimate:
    """:func:`check_run` for ``n_configs`` runs of a validated case (its [simulation] and [wave] keys);
    ``stored`` (default: a single run stores its series, a batch does not)."""
    sim, wave = case["simulation"], case["wave"]
    irregular = wave["type"] != "regular"
    n_freq = int(wave.get("n_frequencies") or 0) if irregular else 0
    period = wave.get("period") if not irregular else None
    est = estimate_run(
        sim["duration"],
        sim["time_step"],
        sim["output_interval"],
        n_configs,
        n_freq,
        stored=(n_configs == 1) if stored is None else stored,
        period=period,
    )
    return check_run(est, what or ("this sweep" if n_configs > 1 else "this run"))


def check_spectrum(n: int, what: str = "this spectrum") -> float:
    """Refuse a spectrum grid of ``n`` frequencies that would not fit in memory; returns the estimate [bytes]."""
    need = 8.0 * float(n) * DOUBLES_PER_FREQUENCY
    limit = memory_limit()
    if need > limit:
        raise InputError(
            f"{what} of --n {n} frequencies would need about {format_bytes(need)} of memory, more than the {format_bytes(limit)} this process may use; reduce --n"
        )
    return need
