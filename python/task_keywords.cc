#include "python/task_keywords.h"

#include <pybind11/stl.h>

namespace ident {
namespace python {

#define IDENT_FIELD(Options, expr) \
  +[](Options& o) -> auto& { return o.expr; }
#define IDENT_ID(expr) IDENT_FIELD(IdentifyTaskOptions, expr)
#define IDENT_EX(expr) IDENT_FIELD(ExciteTaskOptions, expr)
#define IDENT_SIM(expr) IDENT_FIELD(SimulateTaskOptions, expr)
#define IDENT_INS(expr) IDENT_FIELD(InspectTaskOptions, expr)

const KeywordTable<IdentifyTaskOptions>& IdentifyKeywords() {
  static const KeywordTable<IdentifyTaskOptions> keywords = {
      {"output", Keyword(IDENT_ID(output))},
      {"method", Word(IDENT_ID(method), {"ols", "wls", "huber", "cauchy",
                                         "tukey", "tls", "iv", "didim"})},
      {"std", Word(IDENT_ID(std_source), {"auto", "white", "correlated"})},
      {"reference", Keyword(IDENT_ID(reference))},
      {"root", Keyword(IDENT_ID(chain.root))},
      {"tip", Keyword(IDENT_ID(chain.tip))},
      {"joints", Keyword(IDENT_ID(chain.joints))},
      {"payload_link", Keyword(IDENT_ID(chain.payload_link))},
      {"hold", Keyword(IDENT_ID(chain.hold))},
      {"package_path", Keyword(IDENT_ID(chain.package_path))},
      {"nominal", Keyword(IDENT_ID(nominal))},
      {"kp", Keyword(IDENT_ID(kp))},
      {"kd", Keyword(IDENT_ID(kd))},
      {"substeps", Keyword(IDENT_ID(substeps), Bound::kAboveZero)},
      {"validate", Keyword(IDENT_ID(validate))},
      {"cutoff", Keyword(IDENT_ID(estimation.preparation.cutoff_hz),
                         Bound::kAtLeastZero)},
      {"order", Keyword(IDENT_ID(estimation.preparation.order))},
      {"derive", Keyword(IDENT_ID(estimation.preparation.derive_rates))},
      {"savitzky_golay", Keyword(IDENT_ID(savitzky_golay))},
      {"decimate", Keyword(IDENT_ID(estimation.preparation.decimation),
                           Bound::kAboveZero)},
      {"margin", Keyword(IDENT_ID(estimation.preparation.margin),
                         Bound::kAtLeastZero)},
      {"min_speed", Keyword(IDENT_ID(estimation.preparation.min_speed),
                            Bound::kAtLeastZero)},
      {"topic", Keyword(IDENT_ID(format.topic))},
      {"sample_period",
       Keyword(IDENT_ID(format.sample_period), Bound::kAboveZero)},
      {"torque_cutoff",
       Keyword(IDENT_ID(estimation.preparation.torque_cutoff_hz),
               Bound::kAtLeastZero)},
      {"resample_rate",
       Keyword(IDENT_ID(estimation.preparation.resampling.rate_hz),
               Bound::kAboveZero)},
      {"max_gap",
       Keyword(IDENT_ID(estimation.preparation.resampling.max_gap_steps))},
      {"log_format", Keyword(IDENT_ID(log_format))},
      {"torque_constants", Keyword(IDENT_ID(format.torque_constants))},
      {"time_column", Keyword(IDENT_ID(format.time_column))},
      {"position_columns", Keyword(IDENT_ID(format.position_pattern))},
      {"torque_columns", Keyword(IDENT_ID(format.torque_pattern))},
      {"torque_file", Keyword(IDENT_ID(format.torque_path))},
      {"degrees", Keyword(IDENT_ID(format.degrees))},
      {"motor_side", Keyword(IDENT_ID(format.motor_side))},
      {"position_offsets", Keyword(IDENT_ID(format.position_offsets))},
      {"physically_consistent",
       Keyword(IDENT_ID(estimation.physically_consistent))},
      {"prior_weight", Keyword(IDENT_ID(estimation.consistent.prior_weight),
                               Bound::kAtLeastZero)},
      {"bootstrap", Keyword(IDENT_ID(estimation.consistent.bootstrap),
                            Bound::kAtLeastZero)},
      {"bootstrap_block",
       Keyword(IDENT_ID(estimation.consistent.bootstrap_block),
               Bound::kAboveZero)},
      {"export_model", Keyword(IDENT_ID(export_model))},
      {"friction", Word(IDENT_ID(friction), {"linear", "stribeck", "sigmoid"})},
      {"export_urdf", Keyword(IDENT_ID(export_urdf))},
      {"export_mjcf", Keyword(IDENT_ID(export_mjcf))},
      {"robust_scale", Keyword(IDENT_ID(robust_scale))},
      {"ignore_unknown_columns",
       Keyword(IDENT_ID(format.ignore_unknown_columns))},
      {"payload", Keyword(IDENT_ID(payload))},
      {"unloaded", Keyword(IDENT_ID(unloaded))},
      {"known_payload_mass", Keyword(IDENT_ID(known_payload_mass))},
      {"known_payload_com", Keyword(IDENT_ID(known_payload_com))},
      {"export_payload", Keyword(IDENT_ID(export_payload))},
      {"current_columns", Keyword(IDENT_ID(format.current_pattern))},
  };
  return keywords;
}

const KeywordTable<ExciteTaskOptions>& ExciteKeywords() {
  static const KeywordTable<ExciteTaskOptions> keywords = {
      {"output", Keyword(IDENT_EX(output))},
      {"evaluate", Keyword(IDENT_EX(evaluate))},
      {"harmonics", Keyword(IDENT_EX(harmonics))},
      {"period", Keyword(IDENT_EX(period))},
      {"rate", Keyword(IDENT_EX(rate))},
      {"start", Keyword(IDENT_EX(start))},
      {"home", Keyword(IDENT_EX(home))},
      {"seed", Keyword(IDENT_EX(seed))},
      {"random", Keyword(IDENT_EX(random))},
      {"criterion", Word(IDENT_EX(criterion), {"cond", "logdet"})},
      {"grid", Keyword(IDENT_EX(design.grid))},
      {"restarts", Keyword(IDENT_EX(design.restarts))},
      {"iterations", Keyword(IDENT_EX(design.max_iterations))},
      {"floor", Keyword(IDENT_EX(floor))},
      {"box", Keyword(IDENT_EX(box))},
      {"workspace_from_link", Keyword(IDENT_EX(design.workspace.first_link))},
      {"clearance", Keyword(IDENT_EX(design.workspace_clearance))},
      {"self_collision", Keyword(IDENT_EX(self_collision))},
      {"no_floor", Keyword(IDENT_EX(no_floor))},
      {"allow_pair", Keyword(IDENT_EX(allow_pair))},
      {"srdf", Keyword(IDENT_EX(srdf))},
      {"no_srdf", Keyword(IDENT_EX(no_srdf))},
      {"root", Keyword(IDENT_EX(chain.root))},
      {"hold", Keyword(IDENT_EX(chain.hold))},
      {"package_path", Keyword(IDENT_EX(chain.package_path))},
      {"velocity_scale", Keyword(IDENT_EX(velocity_scale))},
      {"acceleration_scale", Keyword(IDENT_EX(acceleration_scale))},
      {"tip", Keyword(IDENT_EX(chain.tip))},
      {"joints", Keyword(IDENT_EX(chain.joints))},
      {"link_distance", Keyword(IDENT_EX(link_distance))},
      {"torque_margin", Keyword(IDENT_EX(design.torque_margin))},
      {"html", Keyword(IDENT_EX(html))},
      {"export", Keyword(IDENT_EX(exports))},
      {"lookahead_time", Keyword(IDENT_EX(lookahead_time))},
      {"servo_gain", Keyword(IDENT_EX(servo_gain))},
      {"ignore_torque_limits", Keyword(IDENT_EX(ignore_torque_limits))},
  };
  return keywords;
}

const KeywordTable<SimulateTaskOptions>& SimulateKeywords() {
  static const KeywordTable<SimulateTaskOptions> keywords = {
      {"output", Keyword(IDENT_SIM(output))},
      {"root", Keyword(IDENT_SIM(chain.root))},
      {"tip", Keyword(IDENT_SIM(chain.tip))},
      {"joints", Keyword(IDENT_SIM(chain.joints))},
      {"payload_link", Keyword(IDENT_SIM(chain.payload_link))},
      {"hold", Keyword(IDENT_SIM(chain.hold))},
      {"package_path", Keyword(IDENT_SIM(chain.package_path))},
      {"closed_loop", Keyword(IDENT_SIM(simulation.closed_loop))},
      {"kp", Keyword(IDENT_SIM(kp))},
      {"kd", Keyword(IDENT_SIM(kd))},
      {"substeps", Keyword(IDENT_SIM(simulation.substeps))},
      {"nominal", Keyword(IDENT_SIM(nominal))},
      {"log_every", Keyword(IDENT_SIM(simulation.log_every))},
      {"q_noise", Keyword(IDENT_SIM(q_noise))},
      {"tau_noise", Keyword(IDENT_SIM(tau_noise))},
      {"encoder_counts", Keyword(IDENT_SIM(encoder_counts))},
      {"outliers", Keyword(IDENT_SIM(noise.outlier_fraction))},
      {"outlier_size", Keyword(IDENT_SIM(noise.outlier_size))},
      {"positions_only", Keyword(IDENT_SIM(simulation.positions_only))},
      {"time_jitter",
       Keyword(IDENT_SIM(simulation.clock.jitter), Bound::kAtLeastZero)},
      {"time_gaps", Keyword(IDENT_SIM(time_gaps))},
      {"seed", Keyword(IDENT_SIM(simulation.seed))},
      {"payload", Keyword(IDENT_SIM(payload))},
      {"torque_constants", Keyword(IDENT_SIM(torque_constants))},
  };
  return keywords;
}

const KeywordTable<InspectTaskOptions>& InspectKeywords() {
  static const KeywordTable<InspectTaskOptions> keywords = {
      {"q", Keyword(IDENT_INS(q))},
      {"qd", Keyword(IDENT_INS(qd))},
      {"qdd", Keyword(IDENT_INS(qdd))},
      {"base", Keyword(IDENT_INS(base))},
      {"seed", Keyword(IDENT_INS(seed))},
      {"root", Keyword(IDENT_INS(chain.root))},
      {"tip", Keyword(IDENT_INS(chain.tip))},
      {"joints", Keyword(IDENT_INS(chain.joints))},
      {"hold", Keyword(IDENT_INS(chain.hold))},
      {"package_path", Keyword(IDENT_INS(chain.package_path))},
  };
  return keywords;
}

#undef IDENT_INS
#undef IDENT_SIM
#undef IDENT_EX
#undef IDENT_ID
#undef IDENT_FIELD

}  // namespace python
}  // namespace ident
