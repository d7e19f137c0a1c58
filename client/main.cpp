// clasp: the command-line client of clasp-server (over DDS; domain from --domain or $CLASP_DDS_DOMAIN).
//   clasp query "push the red moon to the top left corner" -k 5 [--json]
//   clasp caption EPISODE [--beam N] [--json]      clasp ingest DATASET      clasp status [--json]
//   clasp eval --data DIR [--json]
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "client/commands.h"
#include "common/error.h"
#include "idl/limits.h"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"clasp: query, caption, ingest, status and eval against clasp-server over Fast DDS"};
  app.require_subcommand(1);
  clasp::client::ClientOptions opts;
  bool json = false;
  app.add_option("--domain", opts.domain, "DDS domain id 0..230 (default: $CLASP_DDS_DOMAIN, else 0)");
  app.add_option("--profile", opts.profile, "Fast DDS XML profile with a clasp_participant profile");
  app.add_option("--timeout", opts.timeout_s, "seconds to wait for each reply");
  app.add_flag("--json", json, "print JSON");

  std::string text, score, episode, dataset;
  // The API's defaults (idl/limits.h); the daemon validates whatever is given.
  uint32_t k = clasp::api::kRequestDefaults.k, beam = clasp::api::kRequestDefaults.beam;
  std::optional<uint32_t> n_best;
  bool frames = false;
  size_t limit = 0;
  std::vector<uint32_t> ks{1, 5, 10};
  auto* query = app.add_subcommand("query", "top-k behaviours for a text");
  query->add_option("text", text, "instruction text")->required();
  query->add_option("-k", k, "number of results")->capture_default_str();
  query->add_option("--score", score, "score name (server default if empty)");
  query->add_flag("--json", json, "print JSON");
  auto* caption = app.add_subcommand("caption", "captions for a behaviour id or DATASET_DIR[:INDEX]");
  caption->add_option("episode", episode, "behaviour id or DATASET_DIR[:INDEX]")->required();
  caption->add_option("--beam", beam, "beam width")->capture_default_str();
  caption->add_option("--n-best", n_best,
                      "captions to return (default: " + std::to_string(clasp::api::kRequestDefaults.n_best) +
                          ", at most the beam)");
  caption->add_flag("--json", json, "print JSON");
  auto* ingest = app.add_subcommand("ingest", "ingest every episode of a simulator dataset");
  ingest->add_option("dataset", dataset, "dataset directory (clasp-sim generate)")->required();
  ingest->add_flag("--frames", frames, "send encoded frames instead of features");
  ingest->add_flag("--json", json, "print JSON");
  auto* status = app.add_subcommand("status", "status of every daemon in the domain");
  status->add_flag("--json", json, "print JSON");
  auto* eval = app.add_subcommand("eval", "batch retrieval evaluation (R@k, latency)");
  eval->add_option("--data", dataset, "dataset directory")->required();
  eval->add_option("--k", ks, "k values")->delimiter(',');
  eval->add_option("--score", score, "score name");
  eval->add_option("--limit", limit, "use at most this many episodes (0 = all)");
  eval->add_flag("--json", json, "print JSON");
  CLI11_PARSE(app, argc, argv);

  try {
    clasp::client::Client client(opts);
    if (*query) return clasp::client::cmd_query(client, text, k, score, json);
    if (*caption) return clasp::client::cmd_caption(client, episode, beam, n_best, json);
    if (*ingest) return clasp::client::cmd_ingest(client, dataset, frames, json);
    if (*status) return clasp::client::cmd_status(client, json);
    if (*eval) return clasp::client::cmd_eval(client, dataset, ks, score, limit, json);
  } catch (const clasp::Error& e) {
    std::fprintf(stderr, "clasp: %s (%s)\n", e.what(), clasp::error_code_name(e.code()));
    return 2;
  }
  return 2;
}
