#include "sim/generate.h"

#include <atomic>
#include <mutex>
#include <thread>

#include "common/error.h"
#include "sim/instructions.h"

namespace clasp::sim {
namespace {

constexpr int kMaxSetupAttempts = 500;

class TrueStateFeatures final : public FeatureSource {
 public:
  int dim() const override { return kStateDim; }
  std::string name() const override { return "true_state"; }
  void encode(const BoardState& s, std::span<float> out, std::vector<uint8_t>* png) override {
    state_vector(s, out);
    CLASP_CHECK(png == nullptr, "the true-state feature source cannot produce frames");
  }
};

}  // namespace

std::unique_ptr<FeatureSource> make_true_state_features() { return std::make_unique<TrueStateFeatures>(); }

TaskFamily episode_family(uint64_t index) { return static_cast<TaskFamily>(index % kNumTaskFamilies); }

Task setup_episode(const GenerateConfig& config, uint64_t index, World& world, Episode& episode) {
  Rng rng = Rng::stream(config.seed, index);
  const TaskFamily family = episode_family(index);
  // unseen: about half the episodes carry a held-out combination, the rest a held-out phrasing.
  const bool want_held_out_label =
      config.split == Split::kUnseen && rng.bernoulli(config.unseen_combo_fraction);
  for (int attempt = 0; attempt < kMaxSetupAttempts; ++attempt) {
    world.reset(rng);
    const BoardState start = world.state();
    auto task = Task::sample(family, start, rng);
    if (!task) continue;  // LT FAILURE: resample the layout
    const SemanticLabel& label = task->label();
    const bool held = label_held_out(label);
    if (config.split == Split::kTrain && held) continue;
    if (want_held_out_label && !held) continue;
    std::vector<std::string> candidates = split_phrasings(label, config.split);
    if (candidates.empty()) continue;
    episode.id = index;
    episode.seed = config.seed;
    episode.label = label;
    episode.instruction = candidates[rng.below(candidates.size())];
    // train episodes list only train phrasings, so held-out words never reach training.
    episode.phrasings = config.split == Split::kTrain ? std::move(candidates) : all_phrasings(label);
    return *task;
  }
  CLASP_CHECK(false, "episode ", index, ": no valid ", family_name(family), " task in ", kMaxSetupAttempts,
              " layouts for split ", split_name(config.split));
  return Task::from_label({}, {});
}

Episode generate_episode(const GenerateConfig& config, uint64_t index, World& world, FeatureSource& features) {
  Episode e;
  const Task task = setup_episode(config, index, world, e);
  e.success = run_demonstration(world, task, config.max_steps, config.extra_steps, e.states, e.actions,
                                config.demonstrator);
  e.feature_dim = features.dim();
  e.features.resize(e.states.size() * static_cast<size_t>(e.feature_dim));
  if (config.frames) e.frames.resize(e.states.size());
  for (size_t t = 0; t < e.states.size(); ++t)
    features.encode(e.states[t],
                    std::span<float>(e.features.data() + t * e.feature_dim, static_cast<size_t>(e.feature_dim)),
                    config.frames ? &e.frames[t] : nullptr);
  return e;
}

Dataset generate_dataset(const GenerateConfig& config, const FeatureSourceFactory& make_features,
                         const std::function<void(uint64_t, uint64_t)>& progress) {
  CLASP_CHECK(config.threads >= 1 && config.threads <= 256, "threads must be in [1, 256], got ", config.threads);
  CLASP_CHECK(config.episodes <= 10'000'000, "too many episodes: ", config.episodes);
  CLASP_CHECK(config.max_steps >= 1 && config.max_steps <= 10'000, "max_steps must be in [1, 10000]");
  Dataset d;
  d.split = std::string(split_name(config.split));
  d.episodes.resize(config.episodes);
  std::atomic<uint64_t> next{0};
  std::mutex mu;
  uint64_t done = 0, successes = 0;
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      World world(config.world);
      auto features = make_features();
      for (uint64_t i = next++; i < config.episodes; i = next++) {
        d.episodes[i] = generate_episode(config, i, world, *features);
        std::lock_guard<std::mutex> lock(mu);
        ++done;
        successes += d.episodes[i].success;
        if (progress) progress(done, successes);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      next = config.episodes;  // stop the others
    }
  };
  const int n = static_cast<int>(std::min<uint64_t>(config.threads, std::max<uint64_t>(1, config.episodes)));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return d;
}

}  // namespace clasp::sim
