"""The run's monitor and its checks: what stops a run (divergence, a wheel
lift-off, a singular main task) and what only warns (a discrete-loop margin
below 1). A check is a callable root context → None or an event dict with
at least "type" and "message", with a `period` (s): it is called at most
once per period (0: at every step); a check with `warnings` and `metrics()`
never stops the run and reports through the results' meta.

`RunMonitor` checks a run in one of two ways (diagrams.running.simulate picks):

- as the Simulator's monitor, after every integration step (`__call__`);
- from the control-step log (`check_steps`), on the samples a chunk of the
  run recorded: no Python callback per step. The samples are the states at
  t_k = k h (diagrams.running.metrics: Drake publishes at t_k before the updates at
  t_k, when the per-step monitor would look too), so the event and its time
  are those the per-step monitor finds when the integration steps are the
  control steps, and within one control period otherwise. A check for this
  way also has `step_keys` (the step-log signals it reads) and
  `first_event(t, steps)` (the first event among some samples).
"""

import numpy as np
from pydrake.systems.framework import EventStatus

from systems.controllers.adaptive_neural_controller import discrete_loop_margin
from systems.primitives.small_linalg import smallest_singular_value


# What the monitor returns after a step that found nothing (made once).
_NOTHING = EventStatus.DidNothing()


class RunMonitor:
    """Simulator monitor: fails the run when the plant state turns non-finite,
    a velocity exceeds its limit, or one of the extra checks reports an event;
    keeps the event (a dict with type, time and message).
    """

    def __init__(self, plant, plant_context, max_speed, speed_names, checks=()):
        self._plant = plant
        self._state = plant_context.get_continuous_state_vector()
        self._nq = plant.num_positions()
        # v as a read-only view of the context's state (it follows every step:
        # no copy and no call into Drake per step).
        self._v = self._state.value()[self._nq:]
        self._max_speed = max_speed
        self._max_speed_sq = max_speed ** 2
        self._names = speed_names
        self._checks = tuple(checks)
        self._periods = [float(check.period) for check in self._checks]
        self._due = [-np.inf] * len(self._checks)  # each check's next time (s)
        self._next_due = -np.inf if self._checks else np.inf
        self.event = None
        self.interrupt = None  # set by a signal handler: an event dict

    @property
    def step_keys(self):
        """The step-log signals `check_steps` reads: "state" and the checks'."""
        keys = ["state"]
        for check in self._checks:
            keys += [key for key in getattr(check, "step_keys", ()) if key not in keys]
        return keys

    def checks_steps(self, step_keys):
        """True when `check_steps` can do this monitor's work from a step log
        with these signals: every check has `first_event`, and `step_keys`
        holds the monitor's."""
        return (all(hasattr(check, "first_event") for check in self._checks)
                and set(step_keys).issuperset(self.step_keys))

    def check_steps(self, t, steps):
        """The first event among new control-step samples, as the per-step
        monitor would have found it; None if there is none.

        Args:
            t: the samples' times (T,), s, after those of the last call.
            steps: step-log key → (T, k) array, for each of `step_keys`.
        Returns the event (also kept as self.event, with the sample's time)
        and the index of its sample; None when the samples hold none (the
        checks then stand ready for the next samples).
        """
        x = steps["state"]
        v = x[:, self._nq:]
        stop, by = len(t), len(self._checks)  # the stopping sample; who stops (order)
        event = None
        for j in np.flatnonzero(~(np.einsum("ij,ij->i", v, v) <= self._max_speed_sq)):
            event = self._divergence(x[j])
            if event is not None:
                stop, by = int(j), -1
                break
        # Checks that stop a run, in order: a tie at one sample goes to the earlier.
        warn_only = [i for i, c in enumerate(self._checks) if hasattr(c, "warnings")]
        for i, check in enumerate(self._checks):
            if i in warn_only:
                continue
            found = self._first_event(i, t, steps, stop)
            if found is not None:
                (stop, event), by = found, i
        # Checks that only warn: the samples the per-step monitor would have shown
        # them (at the stopping sample, those before the check that stopped the run).
        for i in warn_only:
            self._first_event(i, t, steps, stop + 1 if event is not None and i < by else stop)
        if event is None:
            return None
        self.event = dict(event, time=float(t[stop]),
                          message=f"at t = {t[stop]:.4f} s: {event['message']}")
        return self.event, stop

    def _first_event(self, i, t, steps, limit):
        """Check i on its due samples among the first `limit`: (index, event)
        of its first event, or None; advances its due time."""
        period, due = self._periods[i], self._due[i]
        if period == 0.0:
            rows = np.arange(np.searchsorted(t, due), limit)
        else:
            rows = []
            j = int(np.searchsorted(t, due))
            while j < limit:
                rows.append(j)
                due = t[j] + period
                j = int(np.searchsorted(t, due))
            rows = np.array(rows, dtype=int)
            self._due[i] = due
        if rows.size == 0:
            return None
        check = self._checks[i]
        found = check.first_event(t[rows], {key: steps[key][rows] for key in check.step_keys})
        if found is None:
            return None
        return int(rows[found[0]]), found[1]

    def __call__(self, root_context):
        if self.interrupt is not None:
            return self._fail(root_context, self.interrupt)
        v = self._v
        if not v.dot(v) <= self._max_speed_sq:  # else every |v_i| ≤ max; NaN fails
            event = self._divergence(self._state.CopyToVector())
            if event is not None:
                return self._fail(root_context, event)
        if self._next_due != np.inf and root_context.get_time() >= self._next_due:
            event = self._run_checks(root_context)
            if event is not None:
                return self._fail(root_context, event)
        return _NOTHING

    def _run_checks(self, root_context):
        """Calls the checks that are due; the first event, or None."""
        t = root_context.get_time()
        due = self._due
        for i, check in enumerate(self._checks):
            if t < due[i]:
                continue
            due[i] = t + self._periods[i]
            event = check(root_context)
            if event is not None:
                return event
        self._next_due = min(due)
        return None

    def _divergence(self, x):
        if not np.all(np.isfinite(x)):
            bad = int(np.flatnonzero(~np.isfinite(x))[0])
            return {"type": "divergence", "message": f"plant state x[{bad}] is {x[bad]}"}
        speeds = np.abs(x[self._nq:])
        i = int(np.argmax(speeds))
        if speeds[i] <= self._max_speed:
            return None
        return {"type": "divergence",
                "message": f"{self._names[i]} speed |v| = {speeds[i]:.4g} exceeds "
                           f"max_joint_speed = {self._max_speed:g}"}

    def _fail(self, root_context, event):
        t = root_context.get_time()
        self.event = dict(event, time=t, message=f"at t = {t:.4f} s: {event['message']}")
        return EventStatus.Failed(self._plant, self.event["message"])


def MonitorStepPorts(plant, checks):
    """What RunMonitor.check_steps reads from the control-step log, for a
    builder's StepLogs: the plant's state as "state", and the ports the
    checks ask for (their `step_ports`)."""
    ports = {"state": plant.get_state_output_port()}
    for check in checks:
        ports.update(getattr(check, "step_ports", {}))
    return ports


def MakeLiftOffCheck(support_forces, period=0.0):
    """The lift-off check: None, or the event dict(type="lift_off", wheel=...,
    support_forces=[...], message=...) for the first contact whose N_i is below
    the SupportForces system's threshold.

    Args:
        support_forces: the SupportForces system in the diagram.
        period: evaluate at most once per `period` of simulated time (s);
            0 checks at every step. N at the end of a step needs a wheel-
            constraint evaluation at that state (the controllers' w2 uses the
            same one), so a period trades detection delay for a little speed.
    """
    port = support_forces.GetOutputPort("support_forces")
    threshold = support_forces.lift_off_threshold
    names = support_forces.wheel_names

    def event_of(N):
        low = np.flatnonzero(N < threshold)
        i = int(low[np.argmin(N[low])])
        return {"type": "lift_off", "wheel": names[i], "support_forces": N.tolist(),
                "message": f"{names[i]} wheel lifts off: N = [{N[0]:.1f}, {N[1]:.1f}, "
                           f"{N[2]:.1f}] N (threshold {threshold:g} N)"}

    def check(root_context):
        N = port.Eval(support_forces.GetMyContextFromRoot(root_context))
        if N[0] >= threshold and N[1] >= threshold and N[2] >= threshold:
            return None
        if not np.any(N < threshold):  # NaN (the run monitor reports a non-finite state)
            return None
        return event_of(N)

    def first_event(t, steps):
        N = steps["support_forces"]
        rows = np.flatnonzero(np.any(N < threshold, axis=1))
        return None if rows.size == 0 else (int(rows[0]), event_of(N[rows[0]]))

    check.period, check.step_keys, check.first_event = period, ("support_forces",), first_event
    return check


def MakeSingularityCheck(plant, jacobian, threshold, task, period=0.0):
    """The singularity check: the `singularity` event when the smallest
    singular value of the main task's Jacobian falls below threshold.

    Args:
        plant: the MultibodyPlant in the diagram.
        jacobian: q (the plant's positions) → the main task's Jacobian (m, k).
        threshold: σ_min below which the task is singular.
        task: the task's name, for the message.
        period: evaluate at most once per `period` of simulated time (s); 0
            checks after every step (about 15 µs a call inside a planar run).
    """
    nq = plant.num_positions()

    def event_at(q):
        sigma = smallest_singular_value(np.ascontiguousarray(jacobian(q), dtype=float))
        if not sigma < threshold:  # NaN: the monitor reports a non-finite state
            return None
        return {"type": "singularity", "task": task, "sigma_min": sigma,
                "message": f"main task ({task}) is singular: smallest singular value "
                           f"{sigma:.5g} < singularity_threshold {threshold:g}"}

    def check(root_context):
        # q from the (continuous) state: a third of GetPositions' cost.
        state = plant.GetMyContextFromRoot(root_context).get_continuous_state_vector()
        return event_at(state.CopyToVector()[:nq])

    def first_event(t, steps):
        for j, x in enumerate(steps["state"]):
            event = event_at(x[:nq])
            if event is not None:
                return j, event
        return None

    check.period, check.step_keys, check.first_event = period, ("state",), first_event
    return check


class LoopMarginCheck:
    """A check that never stops the run: at t = 0 and every `period` s it
    evaluates RANNC's discrete-loop margin
    (systems.controllers.adaptive_neural_controller.discrete_loop_margin) at the current
    state, with M̄ of the simulated plant and the resolver's J_E.

    Args:
        model: a MobileManipulatorModel of the simulated plant (own context).
        resolver: the EgpmResolver in the diagram (its J_E output), or None
            for a loop on the speeds themselves (J_E = I: the multi-priority
            controller's M̄ ṡ = −K s).
        plant: the MultibodyPlant in the diagram.
        reduced_speeds: indices of q̇ in the plant's velocities.
        row_names: names of the rows of x_E, for the message.
        gains: effective gains per row (effective_gains); h: control period (s).

    `warnings` holds an event (type "discrete_loop_margin") the first time the
    margin falls below 1 and whenever the rows taking part change; `metrics()`
    gives the lowest margin and its time.
    """

    def __init__(self, model, resolver, plant, reduced_speeds, row_names, gains, h, period):
        self._model, self._resolver, self._plant = model, resolver, plant
        self._port = None if resolver is None else resolver.GetOutputPort("J_E")
        # What check_steps reads, and what a builder logs every step for it:
        # J_E as the last n² entries of extended_task, which the controller
        # evaluates every step anyway (the J_E port would be one more Python
        # callback a step).
        self.step_keys = ("state",) if resolver is None else ("state", "J_E")
        n = len(gains)
        self.step_ports = {} if resolver is None else {
            "J_E": (resolver.GetOutputPort("extended_task"), 5 * n, 5 * n + n * n)}
        self._identity = np.eye(len(gains))
        self._space = "x_E" if resolver is not None else "q̇"
        self._speeds = plant.num_positions() + np.asarray(reduced_speeds, dtype=int)
        self._row_names = list(row_names)
        self._gains, self._h = np.asarray(gains, float), h
        self.period = period
        self._rows = None
        self.warnings = []
        self._lowest = (np.inf, 0.0)

    def __call__(self, root_context):
        state = self._plant.get_state_output_port().Eval(
            self._plant.GetMyContextFromRoot(root_context))
        J_E = None if self._port is None else self._port.Eval(
            self._resolver.GetMyContextFromRoot(root_context))
        self._check(root_context.get_time(), state, J_E)

    def first_event(self, t, steps):
        """The check at logged samples (RunMonitor.check_steps): never an event."""
        for j, state in enumerate(steps["state"]):
            self._check(float(t[j]), state, steps["J_E"][j] if self._port is not None else None)

    def _check(self, t, state, J_E):
        """The margin at time t of state [q; v] and J_E (row-major; None: I)."""
        n, nq = len(self._gains), self._plant.num_positions()
        J_E = self._identity if J_E is None else J_E.reshape(n, n)
        M_bar = self._model.reduced_dynamics(state[:nq], state[self._speeds])[0]
        result = discrete_loop_margin(J_E, M_bar, self._gains, self._h)
        margin = result["margin"]
        if margin < self._lowest[0]:
            self._lowest = (margin, t)
        rows = result["rows"] if margin < 1.0 else None
        if rows is not None and rows != self._rows:
            names = ", ".join(self._row_names[i] for i in rows)
            gains = ", ".join(f"{self._gains[i]:.4g}" for i in rows)
            self.warnings.append({
                "type": "discrete_loop_margin", "time": t, "margin": margin, "rows": rows,
                "message": f"at t = {t:.4f} s: discrete loop margin {margin:.3g} < 1 on rows "
                           f"{names} of {self._space}: effective gain {gains} against the "
                           f"per-row bound 2 λ_min(J_E⁻ᵀ M̄ J_E⁻¹)/h = {result['limit']:.3g}"})
        self._rows = rows

    def metrics(self):
        return {"min_loop_margin": self._lowest[0], "min_loop_margin_time": self._lowest[1]}


class RelaxationCheck:
    """A check that never stops the run: reads the hierarchical QP's
    per-step ``qp_relaxation`` [constraint groups relaxed, first level
    skipped] from the control-step log and records a warning (type
    "qp_relaxation", with the time, the groups relaxed and the level
    skipped) at every step where it changes to a nonzero value; `metrics()`
    gives the number of relaxed steps and the first one's time.

    Args:
        port: the controller's qp_relaxation output (logged every step as "qp_relaxation").
        predicted: its predicted_support_forces output (N0 + B_N q̈*, the
            support forces of the step's own torque on its model), or None;
            `metrics()` then also gives their least value over the steps.
    """

    GROUPS = ("none", "position", "position, speed", "position, speed, support",
              "all (q̈ = 0)")

    def __init__(self, port, predicted=None):
        self.step_keys = ("qp_relaxation",) + (() if predicted is None else
                                               ("predicted_support_forces",))
        self.step_ports = {"qp_relaxation": port, **(
            {} if predicted is None else {"predicted_support_forces": predicted})}
        self._least = (float("inf"), float("nan"))
        self.period = 0.0
        self.warnings = []
        self._last = (0.0, 0.0)
        self._steps, self._first = 0, float("nan")

    def __call__(self, root_context):
        return None  # read from the step log (first_event)

    def first_event(self, t, steps):
        """Records the warnings among the samples; never an event."""
        r = steps["qp_relaxation"]
        if "predicted_support_forces" in steps and len(t):
            low = steps["predicted_support_forces"].min(axis=1)
            j = int(np.argmin(low))
            if low[j] < self._least[0]:
                self._least = (float(low[j]), float(t[j]))
        relaxed = np.flatnonzero(np.any(r != 0.0, axis=1))
        if relaxed.size and self._steps == 0:
            self._first = float(t[relaxed[0]])
        self._steps += int(relaxed.size)
        for j in range(len(t)):
            value = (float(r[j, 0]), float(r[j, 1]))
            if value != self._last and value != (0.0, 0.0):
                groups = self.GROUPS[min(int(value[0]), len(self.GROUPS) - 1)]
                self.warnings.append({
                    "type": "qp_relaxation", "time": float(t[j]), "relaxed_groups": value[0],
                    "skipped_level": value[1],
                    "message": f"at t = {t[j]:.4f} s: QP constraints relaxed: {groups}; "
                               f"first level skipped: {int(value[1]) or 'none'}"})
            self._last = value
        return None

    def metrics(self):
        out = {"qp_relaxed_steps": self._steps, "qp_first_relaxed_time": self._first}
        if "predicted_support_forces" in self.step_keys:
            out["min_predicted_support_force"], out["min_predicted_support_force_time"] = \
                self._least
        return out
