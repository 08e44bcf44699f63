"""Desired task motions of the planar arm (seed 001, Sec. V).

Each task's desired value is either a circle (a 2-D position task),
x_d(t) = c + ρ [sin(ω t), cos(ω t)], or a ramp (a 1-D angle task),
x_d(t) = c + ω t; with ω = 0 a ramp is a constant. The paper's three tasks:
a circle of radius 1 m about (0.2, 0.15) at ω = 0.25 rad/s, the last link's
angle π/2 − 0.25 t, and q1 = 35°.
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer


class TaskReferences:
    """x_d, ẋ_d, ẍ_d of stacked circle and ramp references.

    Args:
        dims: size of each task (2: circle, 1: ramp).
        offsets: c of each task (list of length m_i).
        radii: ρ of each circle (ignored for ramps), m.
        rates: ω of each task, rad/s.
    """

    def __init__(self, dims, offsets, radii, rates):
        self.size = int(sum(dims))
        self._offset = np.concatenate([np.broadcast_to(np.asarray(c, float), (m,))
                                       for c, m in zip(offsets, dims)])
        self._ramp_rate = np.zeros(self.size)
        self._circles = []  # (start index, ρ, ω)
        start = 0
        for m, rho, w in zip(dims, radii, rates):
            if m == 2:
                self._circles.append((start, float(rho), float(w)))
            elif m == 1:
                self._ramp_rate[start] = w
            else:
                raise ValueError(f"a task reference has size 1 (ramp) or 2 (circle), not {m}")
            start += m

    def __call__(self, t):
        x = self._offset + self._ramp_rate * t
        xd = self._ramp_rate.copy()
        xdd = np.zeros(self.size)
        for i, rho, w in self._circles:
            s, c = math.sin(w * t), math.cos(w * t)
            x[i] += rho * s
            x[i + 1] += rho * c
            xd[i] = rho * w * c
            xd[i + 1] = -rho * w * s
            xdd[i] = -rho * w * w * s
            xdd[i + 1] = -rho * w * w * c
        return x, xd, xdd


class TaskTrajectories(LeafSystem):
    """Source of the desired tasks and their first two time derivatives.

    .. pydrake_system::

        name: TaskTrajectories
        output_ports:
        - x_d
        - xdot_d
        - xddot_d
    """

    def __init__(self, references):
        super().__init__()
        self._references = references
        self._cache = self.DeclareCacheEntry(
            "references",
            ValueProducer(allocate=AbstractValue.Make(()).Clone, calc=self._calc_references),
            {self.time_ticket()})
        for i, name in enumerate(("x_d", "xdot_d", "xddot_d")):
            self.DeclareVectorOutputPort(name, references.size, self._output(i),
                                         {self._cache.ticket()})

    def _calc_references(self, context, abstract_value):
        abstract_value.set_value(self._references(context.get_time()))

    def _output(self, i):
        def calc(context, output):
            output.set_value(self._cache.Eval(context)[i])
        return calc
