#include "models/caption/aux_eval.h"

#include "models/caption/captioner.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/demonstrator.h"
#include "sim/generate.h"
#include "sim/split.h"
#include "sim/state.h"

namespace clasp::caption {

using nlohmann::json;

json CaptionEval::to_json(size_t max_examples) const {
  json ex = json::array();
  for (size_t i = 0; i < examples.size() && i < max_examples; ++i)
    ex.push_back({{"truth", examples[i].truth}, {"caption", examples[i].caption},
                  {"well_formed", examples[i].well_formed}, {"correct", examples[i].correct}});
  return {{"episodes", episodes}, {"accuracy", accuracy()},
          {"well_formed", well_formed_share()}, {"examples", ex}};
}

CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, int beam, int max_length) {
  CLASP_CHECK(beam >= 1 && max_length >= 1, "caption eval: beam and max length must be >= 1");
  CaptionEval ev;
  std::vector<std::vector<float>> actions(data.episodes.size());
  std::vector<models::BehaviourInput> inputs;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    const auto& e = data.episodes[i];
    CLASP_CHECK(e.feature_dim == model.feature_dim(), "episode ", e.id, " has feature_dim ",
                e.feature_dim, " but the model expects ", model.feature_dim());
    actions[i] = models::flat_actions(e);
    inputs.push_back({e.features, actions[i], e.num_steps()});
  }
  const auto zb = model.encode_behaviours(inputs);
  BeamOptions o;
  o.beam_width = beam;
  o.max_length = max_length;
  o.n_best = 1;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    models::MatF z(1, static_cast<Eigen::Index>(zb[i].mean.size()));
    for (size_t d = 0; d < zb[i].mean.size(); ++d) z(0, static_cast<Eigen::Index>(d)) = zb[i].mean[d];
    const auto hyps = caption_beam(heads.lm, heads.mapper, z, o);
    CaptionExample ex;
    ex.truth = data.episodes[i].instruction;
    if (!hyps.empty()) {
      const auto j = judge_caption(model.tokenizer(), hyps[0].tokens, ex.truth);
      ex.caption = j.text;
      ex.well_formed = j.well_formed;
      ex.correct = j.correct;
      ex.log_prob = hyps[0].log_prob;
    }
    ev.episodes += 1;
    ev.correct += ex.correct;
    ev.well_formed += ex.well_formed;
    ev.examples.push_back(std::move(ex));
  }
  return ev;
}

GenerationMode parse_generation_mode(const std::string& name) {
  if (name == "random") return GenerationMode::kRandom;
  if (name == "text") return GenerationMode::kText;
  if (name == "prior") return GenerationMode::kPrior;
  if (name == "demonstrator") return GenerationMode::kDemonstrator;
  throw Error(ErrorCode::kInvalidArgument,
              "generation mode must be random|text|prior|demonstrator, got '" + name + "'");
}

json GenerationEval::to_json() const {
  json fam = json::object();
  for (int f = 0; f < sim::kNumTaskFamilies; ++f) {
    const int n = family_episodes[static_cast<size_t>(f)];
    fam[std::string(sim::family_name(static_cast<sim::TaskFamily>(f)))] = {
        {"episodes", n},
        {"success_rate", n ? double(family_success[static_cast<size_t>(f)]) / n : 0.0}};
  }
  return {{"episodes", episodes}, {"useful_rate", useful_rate()},
          {"success_rate", success_rate()}, {"by_family", fam}};
}

GenerationEval evaluate_generation(const models::ClaspModel* model, const AuxHeads* heads,
                                   const GenerationOptions& o) {
  CLASP_CHECK(o.episodes >= 1 && o.horizon >= 1, "generation eval: episodes and horizon >= 1");
  const bool needs_model = o.mode == GenerationMode::kText || o.mode == GenerationMode::kPrior;
  CLASP_CHECK(!needs_model || (model && heads), "generation eval: mode needs a model and heads");
  sim::GenerateConfig gc;
  gc.split = sim::parse_split(o.split);
  gc.seed = o.seed;
  gc.max_steps = o.horizon;
  GenerationEval ev;
  sim::World world(gc.world);
  Rng noise = Rng::stream(o.seed, 0xA11CEull);
  for (int i = 0; i < o.episodes; ++i) {
    sim::Episode e;
    const sim::Task task = sim::setup_episode(gc, static_cast<uint64_t>(i), world, e);
    const sim::BoardState start = world.state();
    bool success = false;
    sim::BoardState end = start;
    if (o.mode == GenerationMode::kDemonstrator) {
      std::vector<sim::BoardState> states;
      std::vector<sim::Vec2> actions;
      success = sim::run_demonstration(world, task, o.horizon, 0, states, actions, gc.demonstrator);
      end = states.back();
    } else {
      policy::Trajectory tr;
      if (o.mode == GenerationMode::kRandom) {
        tr = policy::rollout_random(world, o.horizon, noise);
      } else {
        models::MatF z(1, model->embed_dim());
        if (o.mode == GenerationMode::kText) {
          const auto g = model->encode_text(e.instruction);
          for (int d = 0; d < z.cols(); ++d) z(0, d) = g.mean[static_cast<size_t>(d)];
        } else {
          models::MatF s0(1, sim::kStateDim);
          sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
          z = heads->prior.sample(s0, noise);
        }
        tr = policy::rollout_policy(world, heads->policy, z, o.horizon);
      }
      for (const auto& s : tr.states) success = success || task.succeeded(s);
      end = tr.states.back();
    }
    const int f = static_cast<int>(task.label().family);
    ev.episodes += 1;
    ev.useful += policy::useful_trajectory(start, end);
    ev.success += success;
    ev.family_episodes[static_cast<size_t>(f)] += 1;
    ev.family_success[static_cast<size_t>(f)] += success;
  }
  return ev;
}

}  // namespace clasp::caption
