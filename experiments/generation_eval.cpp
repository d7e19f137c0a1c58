#include "experiments/generation_eval.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "models/heads/generation.h"
#include "models/policy/rollout.h"
#include "sim/demonstrator.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/split.h"
#include "sim/tasks.h"
#include "sim/state.h"

namespace clasp::experiments {

using nlohmann::json;
using heads::aligned_with_command;
using heads::command_cosine;
using heads::draw_prior_command;
using heads::PriorDrawConfig;
GenerationMode parse_generation_mode(const std::string& name) {
  if (name == "random") return GenerationMode::kRandom;
  if (name == "text") return GenerationMode::kText;
  if (name == "prior") return GenerationMode::kPrior;
  if (name == "demonstrator") return GenerationMode::kDemonstrator;
  throw Error(ErrorCode::kInvalidArgument,
              "generation mode must be random|text|prior|demonstrator, got '" + name + "'");
}

StopMode parse_stop_mode(const std::string& name) {
  if (name == "auto") return StopMode::kAuto;
  if (name == "none") return StopMode::kNone;
  if (name == "done") return StopMode::kDone;
  if (name == "oracle") return StopMode::kOracle;
  if (name == "still") return StopMode::kStill;
  throw Error(ErrorCode::kInvalidArgument,
              "stop mode must be auto|none|done|oracle|still, got '" + name + "'");
}

json GenerationEval::to_json() const {
  json fam = json::object();
  for (int f = 0; f < sim::kNumTaskFamilies; ++f) {
    const int n = family_episodes[static_cast<size_t>(f)];
    fam[std::string(sim::family_name(static_cast<sim::TaskFamily>(f)))] = {
        {"episodes", n},
        {"success_rate", n ? double(family_success[static_cast<size_t>(f)]) / n : 0.0},
        {"final_success_rate", n ? double(family_final_success[static_cast<size_t>(f)]) / n : 0.0},
        {"useful_rate", n ? double(family_useful[static_cast<size_t>(f)]) / n : 0.0}};
  }
  const double n = episodes ? episodes : 1;
  return {{"episodes", episodes},         {"useful_rate", useful_rate()},
          {"success_rate", success_rate()}, {"by_family", fam},
          {"pushed_off_rate", pushed_off / n}, {"still_rate", still / n},
          {"final_success_rate", final_success / n}, {"stopped_rate", stopped / n},
          {"mean_steps", static_cast<double>(steps) / n},
          {"prior_draws_per_episode", prior_draws / n}};
}

namespace {
// What the heads say about following z from s_0, before acting (GenerationTrace).
void describe_start(const heads::Heads& heads, const models::MatF& z, const sim::BoardState& start,
                    GenerationTrace& trace) {
  models::MatF s0(1, sim::kStateDim), a;
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  typename policy::Policy::Cache cache;
  heads.policy.forward(z, s0, a, cache);
  trace.action0 = a.norm();
  if (heads.config.done.enabled) trace.done_p0 = heads.done.probability(z, s0, s0);
  trace.z.assign(z.data(), z.data() + z.size());
}

// What happened along a rollout (GenerationTrace): the first step a stop would have left a useful
// behaviour, the first step a block was off the board, the done head's largest p(done), and the
// imagined reach of the followed z.
void describe_path(const heads::Heads& heads, const std::vector<sim::BoardState>& states,
                   int reach_steps, GenerationTrace& trace) {
  const sim::BoardState& start = states.front();
  models::MatF z(1, static_cast<Eigen::Index>(trace.z.size())), s0(1, sim::kStateDim),
      st(1, sim::kStateDim);
  for (size_t d = 0; d < trace.z.size(); ++d) z(0, static_cast<Eigen::Index>(d)) = trace.z[d];
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  trace.reach = policy::imagined_reach(heads.policy, z, start, reach_steps);
  for (size_t t = 0; t < states.size(); ++t) {
    if (trace.useful_step < 0 && policy::useful_trajectory(start, states[t]))
      trace.useful_step = static_cast<int>(t);
    for (int b = 0; b < sim::kNumBlocks && trace.off_step < 0; ++b)
      if (sim::on_board(start.blocks[static_cast<size_t>(b)].position) &&
          !sim::on_board(states[t].blocks[static_cast<size_t>(b)].position))
        trace.off_step = static_cast<int>(t);
    if (heads.config.done.enabled) {
      sim::state_vector(states[t], std::span<float>(st.data(), static_cast<size_t>(sim::kStateDim)));
      trace.done_max = std::max(trace.done_max, heads.done.probability(z, s0, st));
    }
  }
}
// Everything an episode needs that the options, the heads and the model fix for the whole run.
struct GenerationSetup {
  sim::GenerateConfig gc;
  policy::StopRule stop;  // its oracle and confirm are set per episode
  double temperature = 1;
  bool normalise = false;
  PriorDrawConfig draw;
  double align = 0;
  int horizon = 0;  // control steps per learned behaviour
};

// The stop rule of a learned rollout: the done head's (when on), the prior's own settings, then
// the options' overrides.
policy::StopRule stop_rule(const heads::Heads& heads, const GenerationOptions& o) {
  policy::StopRule stop;
  const bool head = heads.config.done.enabled;
  CLASP_CHECK(o.stop != StopMode::kDone || head,
              "generation eval: --stop done needs heads with a done head (these have none: use "
              "--stop none, or train them with a \"done\" section)");
  if (head && (o.stop == StopMode::kAuto || o.stop == StopMode::kDone))
    stop = policy::StopRule::from_head(heads.done);
  if (o.mode == GenerationMode::kPrior) {  // the prior's own stop settings, when set
    const auto& r = heads.config.prior_rollout;
    if (r.stop_threshold > 0) stop.threshold = r.stop_threshold;
    if (r.stop_patience > 0) stop.patience = r.stop_patience;
  }
  if (o.stop_threshold > 0) stop.threshold = o.stop_threshold;
  if (o.stop_patience > 0) stop.patience = o.stop_patience;
  if (o.stop_hold >= 0) stop.hold = o.stop_hold == 1;
  if (o.stop == StopMode::kStill) {
    CLASP_CHECK(o.stop_still_action > 0, "generation eval: --stop still needs --stop-action > 0");
    stop.still_action = o.stop_still_action;
  }
  return stop;
}

GenerationSetup generation_setup(const models::ClaspModel* model, const heads::Heads* heads,
                                 const GenerationOptions& o) {
  CLASP_CHECK(o.episodes >= 1 && o.horizon >= 1, "generation eval: episodes and horizon >= 1");
  const bool needs_model = o.mode == GenerationMode::kText || o.mode == GenerationMode::kPrior;
  CLASP_CHECK(!needs_model || (model && heads), "generation eval: mode needs a model and heads");
  GenerationSetup s;
  s.gc.split = sim::parse_split(o.split);
  s.gc.seed = o.seed;
  s.gc.max_steps = o.horizon;
  if (needs_model) s.stop = stop_rule(*heads, o);
  s.temperature =
      o.prior_temperature > 0 ? o.prior_temperature : (heads ? heads->config.prior.temperature : 1.0);
  s.normalise = o.prior_normalise >= 0 ? o.prior_normalise == 1 : (heads && heads->config.prior.normalise);
  PriorDrawConfig& draw = s.draw;
  draw = heads ? heads->config.prior_draw : PriorDrawConfig{};
  if (o.prior_resample > 0) draw.resample = o.prior_resample;
  if (o.prior_reject_done >= 0) draw.reject_done = o.prior_reject_done == 1;
  if (o.prior_min_action >= 0) draw.min_action = o.prior_min_action;
  if (o.prior_reach_steps >= 0) draw.reach_steps = o.prior_reach_steps;
  if (o.prior_reach_distance > 0) draw.reach_distance = o.prior_reach_distance;
  CLASP_CHECK(!draw.reject_done || !heads || heads->config.done.enabled,
              "generation eval: prior.reject_done needs heads with a done head");
  CLASP_CHECK(o.prior_horizon >= -1, "generation eval: --prior-horizon must be >= 0");
  s.align = !needs_model ? 0
            : o.stop_align >= 0 ? o.stop_align
                                : heads->config.done.align;
  CLASP_CHECK(s.align >= 0 && s.align < 1, "generation eval: the alignment threshold must be in [0, 1)");
  // Control steps per behaviour: prior-driven ones may have a shorter budget of their own.
  s.horizon = o.horizon;
  if (o.mode == GenerationMode::kPrior) {
    const int own = o.prior_horizon >= 0 ? o.prior_horizon : heads->config.prior_rollout.horizon;
    if (own > 0) s.horizon = std::min(s.horizon, own);
  }
  return s;
}

// One episode's learned rollout: z from the instruction (text) or drawn from the prior, then the
// policy following it under the stop rule.
policy::Trajectory learned_rollout(const models::ClaspModel& model, const heads::Heads& heads,
                                   const GenerationOptions& o, GenerationSetup& s, const sim::Task& task,
                                   const sim::Episode& e, const sim::BoardState& start, sim::World& world,
                                   Rng& noise, GenerationEval& ev, GenerationTrace& trace) {
  models::MatF z(1, model.embed_dim());
  if (o.mode == GenerationMode::kText) {
    const auto g = model.encode_text(e.instruction);
    for (int d = 0; d < z.cols(); ++d) z(0, d) = g.mean[static_cast<size_t>(d)];
  } else {
    z = draw_prior_command(heads, start, noise, s.temperature, s.normalise, s.draw, &trace.samples,
                           &trace.raw_norm);
    ev.prior_draws += trace.samples;
  }
  if (o.traces) describe_start(heads, z, start, trace);
  policy::StopRule& stop = s.stop;
  if (o.stop == StopMode::kOracle)
    stop.oracle = [&task](const sim::BoardState& st) { return task.succeeded(st); };
  const double align = s.align;
  if (align > 0)
    stop.confirm = [&](const policy::Trajectory& so_far) {
      return aligned_with_command(model, so_far, z, align);
    };
  policy::Trajectory tr = policy::rollout_policy(world, heads.policy, z, s.horizon, stop);
  if (o.traces && !tr.actions.empty()) trace.align_end = command_cosine(model, tr, z);
  ev.stopped += tr.stopped_at >= 0;
  trace.stopped_at = tr.stopped_at;
  return tr;
}

// One episode's states, from the demonstrator, random exploration or a learned rollout;
// `success`: the task achieved at some state.
std::vector<sim::BoardState> episode_states(const models::ClaspModel* model, const heads::Heads* heads,
                                            const GenerationOptions& o, GenerationSetup& s,
                                            const sim::Task& task, const sim::Episode& e,
                                            const sim::BoardState& start, sim::World& world, Rng& noise,
                                            GenerationEval& ev, GenerationTrace& trace, bool& success) {
  std::vector<sim::BoardState> states;
  if (o.mode == GenerationMode::kDemonstrator) {
    std::vector<sim::Vec2> actions;
    success = sim::run_demonstration(world, task, o.horizon, 0, states, actions, s.gc.demonstrator);
    return states;
  }
  policy::Trajectory tr;
  if (o.mode == GenerationMode::kRandom) {
    tr = policy::rollout_random(world, o.horizon, noise);
  } else {
    tr = learned_rollout(*model, *heads, o, s, task, e, start, world, noise, ev, trace);
  }
  double executed = 0;
  for (const auto& a : tr.actions) executed += std::hypot(a.x, a.y) / sim::kOracleMaxStep;
  trace.mean_action = tr.actions.empty() ? 0 : executed / static_cast<double>(tr.actions.size());
  for (const auto& st : tr.states) success = success || task.succeeded(st);
  if (o.traces && o.mode != GenerationMode::kRandom)
    describe_path(*heads, tr.states, s.draw.reach_steps > 0 ? s.draw.reach_steps : 15, trace);
  states = std::move(tr.states);
  return states;
}

// Episode i: set up, generated, then counted into `ev` (and its trace, when kept).
void evaluate_episode(int i, const models::ClaspModel* model, const heads::Heads* heads,
                      const GenerationOptions& o, GenerationSetup& s, sim::World& world, Rng& noise,
                      GenerationEval& ev) {
  sim::Episode e;
  const sim::Task task = sim::setup_episode(s.gc, static_cast<uint64_t>(i), world, e);
  const sim::BoardState start = world.state();
  bool success = false;
  GenerationTrace trace;
  const std::vector<sim::BoardState> states =
      episode_states(model, heads, o, s, task, e, start, world, noise, ev, trace, success);
  ev.steps += static_cast<long>(states.size()) - 1;
  const int f = static_cast<int>(task.label().family);
  const bool useful = policy::useful_trajectory(start, states.back());
  bool off = false, moved = false;
  for (int b = 0; b < sim::kNumBlocks; ++b) {
    const auto& p0 = start.blocks[static_cast<size_t>(b)].position;
    const auto& p1 = states.back().blocks[static_cast<size_t>(b)].position;
    off = off || (sim::on_board(p0) && !sim::on_board(p1));
    moved = moved || sim::distance(p0, p1) >= policy::kRearrangedDistance;
  }
  ev.pushed_off += off;
  ev.still += !moved;
  ev.final_success += task.succeeded(states.back());
  if (o.on_episode) o.on_episode(i, e.instruction, states, useful, success);
  if (o.traces) {
    trace.index = i;
    trace.instruction = e.instruction;
    trace.label = task.label();
    trace.start = start;
    trace.steps = static_cast<int>(states.size()) - 1;
    trace.useful = useful;
    trace.success = success;
    trace.moved = moved;
    trace.pushed_off = off;
    o.traces->push_back(std::move(trace));
  }
  ev.episodes += 1;
  ev.useful += useful;
  ev.success += success;
  ev.family_episodes[static_cast<size_t>(f)] += 1;
  ev.family_success[static_cast<size_t>(f)] += success;
  ev.family_final_success[static_cast<size_t>(f)] += task.succeeded(states.back());
  ev.family_useful[static_cast<size_t>(f)] += useful;
}

}  // namespace

GenerationEval evaluate_generation(const models::ClaspModel* model, const heads::Heads* heads,
                                   const GenerationOptions& o) {
  GenerationSetup s = generation_setup(model, heads, o);
  GenerationEval ev;
  sim::World world(s.gc.world);
  Rng noise = Rng::stream(o.seed, 0xA11CEull);
  for (int i = 0; i < o.episodes; ++i) evaluate_episode(i, model, heads, o, s, world, noise, ev);
  return ev;
}

}  // namespace clasp::experiments
