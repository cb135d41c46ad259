"""controller_node's parameter table (ROS-free, read by the node, its --help and the README test)."""
from crane_description.params import Param, ParamTable
from crane_description.shapers import SHAPER_NAMES

from .controller import LAWS

PARAMS = ParamTable("controller_node", "anti-sway controller: control laws, supervision, execute_move action", [
    Param("crane", "hoang_lab", "crane description name (name or name:variant)"),
    Param("control_law", "partial_state", "law: partial_state (plan feedforward + [imu2020] sway feedback) | "
          "smc ([hoang2014] eq. 29/30, trolley tracking only) | feedforward (open loop) | pole_placement ([alfares]) | "
          "lqr (discrete LQR/LQG at the control period, around the plan) | antisway_smc (sliding surface with the "
          "sway)", choices=LAWS),
    Param("mode", "lockstep", "lockstep (answer each joint_states stamp once) | realtime (own wall-clock timer)",
          choices=("lockstep", "realtime")),
    Param("control_period", 0.01, "control period (realtime timer; integrator step)", unit="s", min=0.0,
          min_inclusive=False, max=1.0),
    Param("rope_length", 0.0, "design rope length of the gains (0 = the crane's nominal)", unit="m", min=0.0),
    Param("omega_d", 0.0, "partial_state Butterworth radius (0 = 1.8/1.737 x the first sway mode)", unit="rad/s",
          min=0.0),
    Param("design", "design2", "partial_state design on double-pendulum cranes: design1 (reduced model) | "
          "design2 (partial pole placement, eq. 25)", choices=("design1", "design2")),
    Param("notch", True, "partial_state design2: the eq. 26 notch on the second mode"),
    Param("position_gain", 0.0, "partial_state outer position loop (0 = 0.3 omega_d)", unit="1/s", min=0.0),
    Param("smc_lambda", 2.0, "SMC sliding-surface slope lambda", unit="1/s", min=0.0),
    Param("smc_k", 10.0, "SMC linear gain k", unit="N s/m", min=0.0),
    Param("smc_ks", 2.0, "SMC switching gain k_s", unit="N", min=0.0),
    Param("smc_c", 100.0, "SMC boundary-layer slope c of tanh(c s) (eq. 30)", unit="s/m", min=0.0),
    Param("command_latency", 0.0, "drive dead time the discrete laws (lqr, antisway_smc) are designed for",
          unit="s", min=0.0, max=1.0),
    Param("stop_shaper", "zv", "every controlled stop (cancel, stop, watchdog, timeout): the deceleration ramp "
          "shaped by zv (+T/2) | zvd (+T) | none (the plain ramp: throws the load)", choices=("zv", "zvd", "none")),
    Param("soft_limit_margin", 0.05, "rail soft limits: stop this far inside the rail ends", unit="m", min=0.0),
    Param("state_timeout_s", 0.5, "realtime: joint_states silence (wall clock) before FAULT", unit="s", min=0.0,
          min_inclusive=False),
    Param("sway_timeout_s", 0.3, "sway estimate age before a controlled stop (sim time in lockstep)", unit="s",
          min=0.0, min_inclusive=False),
    Param("sync_sway", True, "lockstep: answer each state once the estimator's estimate of that step is in (of the "
          "previous step for feedforward; docs/architecture.md 'Time'); false only for a stack without an "
          "estimator"),
    Param("use_identified_rope", False, "redesign the lqr (and operator mode's shaper, at the next press from rest) "
          "on the rope the estimator identified (its identify_rope: the estimate's rope_length) on a crane whose "
          "rope no hoist joint measures (in a planned move at the plan's end); never with the estimator's "
          "adaptive"),
    Param("follow_reference", False, "track a plan published on reference (off: planning never moves the crane; "
          "moves go through execute_move)"),
    Param("diagnostics_period_s", 1.0, "period of the /diagnostics status", unit="s", min=0.0,
          min_inclusive=False),
    Param("position_tolerance", 0.005, "execute_move default goal tolerance", unit="m", min=0.0,
          min_inclusive=False),
    Param("plan_method", "zvd", "execute_move without a method: plan with this PlanMove method"),
    Param("plan_timeout_s", 10.0, "wait for plan_move this long", unit="s", min=0.0, min_inclusive=False),
    # ---- operator mode (issue 17; README "Operator mode") ----
    Param("manual_shaper", "zvd", "operator mode: the shaper of the stick's speed reference (crane_description."
          "shapers; umzvd = the reduced-overtravel one, none = unshaped), its frequency from the current rope length",
          choices=SHAPER_NAMES),
    Param("antisway", True, "operator mode: anti-sway on at start (the joy_button_antisway press toggles it; false "
          "= the unshaped speed reference, no sway feedback; a script row's antisway: false also switches it off)"),
    Param("microspeed_fraction", 0.1, "operator mode: the speed scale while microspeed is held", min=0.0,
          min_inclusive=False, max=1.0),
    Param("inching_distance", 0.0, "operator mode: a tap shorter than the core's inching tap time moves this far, "
          "sway-free (0 = off)", unit="m", min=0.0),
    Param("return_to_release", False, "operator mode: after a release, come back to where the stick was released"),
    Param("soft_approach", True, "operator mode: limit the shaped speed near the rail ends (and blocked zones) so "
          "the crane stops sway-free before them"),
    Param("joy_axes_trolley", 0, "Joy axis of the trolley deflection (-1 = unmapped)", min=-1),
    Param("joy_axes_bridge", 1, "Joy axis of the bridge deflection (-1 = unmapped)", min=-1),
    Param("joy_axes_hoist", -1, "Joy axis of the hoist deflection, + = lowering (-1 = unmapped: the default, "
          "because a gamepad trigger rests at +1)", min=-1),
    Param("joy_button_deadman", 0, "Joy button of the deadman: motion only while it is held", min=0),
    Param("joy_button_microspeed", 1, "Joy button of microspeed (held: microspeed_fraction of the speed; -1 = "
          "unmapped)", min=-1),
    Param("joy_button_antisway", 2, "Joy button that toggles anti-sway on its press (-1 = unmapped)", min=-1),
    Param("joy_timeout_s", 0.5, "no Joy for this long (the node's ROS clock) = the stick released, and a "
          "diagnostics WARN", unit="s", min=0.0, min_inclusive=False),
    Param("operator_script", "", "a YAML list of operator rows {t, trolley, bridge, hoist, microspeed, deadman, "
          "antisway} played in lockstep at t_k (sim time) instead of the joy input; the played Joy is published on "
          "joy stamped t_k ('' = none)"),
])

TELEOP_PARAMS = ParamTable("teleop_keyboard", "keyboard master switch for a plain terminal: publishes "
                           "sensor_msgs/Joy on joy (/crane/joy)", [
    Param("rate_hz", 20.0, "Joy publishing rate", unit="Hz", min=1.0, max=200.0),
    Param("step", 0.25, "deflection added by one arrow-key press", min=0.0, min_inclusive=False, max=1.0),
])
