"""moorline's FMUs: a generic pythonfmu adapter over declared channel tables.

Modules (only :mod:`~moorline.fmu.adapter` and :mod:`~moorline.fmu.build` import
pythonfmu; only :mod:`~moorline.fmu.host` imports fmpy, inside its functions):

``channels``  :class:`~moorline.fmu.channels.Channel` (name, unit, description, causality,
    ``read(result)``, ``derivative_of`` for a velocity input),
    :class:`~moorline.fmu.channels.Parameter` and
    :class:`~moorline.fmu.channels.ChannelTable`: each signal declared once, used for the FMU
    variables, the time-series CSV columns and the host harness.
``line``  :data:`~moorline.fmu.line.LINE_CHANNELS`, the line's parameters and
    :class:`~moorline.fmu.line.LineEngine`, the model behind MooringLine.fmu.
``timing``  :class:`~moorline.fmu.timing.InputHistory`: the input path over a
    communication step for ``input_timing = "standard"`` (inputs at t, causal C1
    extrapolation) and ``"end_of_step"`` (inputs at t + h).
``adapter``  :func:`~moorline.fmu.adapter.declare` ``(name, engine, description)`` -> the
    :class:`pythonfmu.Fmi2Slave` class; the engine protocol is
    :class:`~moorline.fmu.adapter.Engine`; failure channels (fmi2Discard, fmi2Terminated,
    log messages, ``last_message``) are described there.
``bundle``  :func:`~moorline.fmu.bundle.load` ``(resources)``: the package copy of one FMU's
    resources under a module name of its own, imported eagerly.
``build``  :func:`~moorline.fmu.build.build` ``(slave, engine, config, out)``.
``host``  :func:`~moorline.fmu.host.simulate` (fmpy's ``simulate_fmu`` raising
    :class:`~moorline.fmu.host.FmuRunError` with the FMU's reason), :class:`FmuFile`,
    :class:`FmuInstance`, :func:`run_series`, :func:`path_reference`.

A new FMU is an engine (a class with the methods of
:class:`~moorline.fmu.adapter.Engine` and a channel table) and a slave module in
``fmu_src/`` that calls ``declare`` on the bundled package (see
``fmu_src/moorline_fmu_slave.py``).
"""
from .channels import INPUT, OUTPUT, Channel, ChannelTable, Parameter
from .line import LINE_CHANNELS

__all__ = ["INPUT", "OUTPUT", "Channel", "ChannelTable", "Parameter", "LINE_CHANNELS"]
