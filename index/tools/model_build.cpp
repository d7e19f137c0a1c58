#include "index/tools/model_build.h"

#include "common/error.h"

#if defined(CLASP_INDEX_WITH_MODELS)
#include "models/clasp_model.h"
#include "sim/episode_io.h"
#endif

namespace clasp::index::tools {

#if defined(CLASP_INDEX_WITH_MODELS)

bool have_model_support() { return true; }

std::vector<Item> encode_dataset(const std::string& model_path, const std::string& data_dir, std::ostream& log) {
  const auto model = models::ClaspModel::load(model_path);
  const sim::Dataset ds = sim::load_dataset(data_dir);
  CLASP_CHECK(!ds.episodes.empty(), data_dir, ": dataset has no episodes");
  std::vector<Item> items;
  items.reserve(2 * ds.episodes.size());
  constexpr size_t kChunk = 128;  // episodes per encoder batch
  for (size_t at = 0; at < ds.episodes.size(); at += kChunk) {
    const size_t end = std::min(ds.episodes.size(), at + kChunk);
    std::vector<models::BehaviourInput> beh;
    std::vector<std::vector<float>> actions(end - at);
    std::vector<std::string> texts;
    for (size_t e = at; e < end; ++e) {
      const sim::Episode& ep = ds.episodes[e];
      auto& a = actions[e - at];
      for (const auto& v : ep.actions) a.push_back(static_cast<float>(v.x)), a.push_back(static_cast<float>(v.y));
      beh.push_back({ep.features, a, ep.num_steps()});
      texts.push_back(ep.instruction);
    }
    const auto zb = model.encode_behaviours(beh);
    const auto zt = model.encode_texts(texts);
    for (size_t e = at; e < end; ++e) {
      const sim::Episode& ep = ds.episodes[e];
      const std::string key = ep.label.key();
      Item b;
      b.id = 2 * ep.id;
      b.modality = Modality::kBehaviour;
      b.mean = zb[e - at].mean;
      b.sigma = zb[e - at].sigma;
      b.meta = {key, ep.instruction, ds.split + "/" + std::to_string(ep.id)};
      Item t;
      t.id = 2 * ep.id + 1;
      t.modality = Modality::kText;
      t.mean = zt[e - at].mean;
      t.sigma = zt[e - at].sigma;
      t.meta = {key, ep.instruction, ds.split + "/" + std::to_string(ep.id)};
      items.push_back(std::move(b));
      items.push_back(std::move(t));
    }
  }
  log << "encoded " << ds.episodes.size() << " episodes of " << data_dir << " (split " << ds.split << ") with "
      << model_path << " (embed_dim " << model.embed_dim() << ")\n";
  return items;
}

#else

bool have_model_support() { return false; }

std::vector<Item> encode_dataset(const std::string&, const std::string&, std::ostream&) {
  CLASP_CHECK_CODE(false, ErrorCode::kUnsupported,
                   "this clasp-index was built without the models and sim modules; "
                   "configure with CLASP_MODULES including sim and models to use --model/--data");
  return {};
}

#endif

}  // namespace clasp::index::tools
