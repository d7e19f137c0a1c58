// `clasp-heads`: trains the heads and writes them as files.
//   clasp-heads train  --model M --data DIR --out HEADS [--config FILE] [--seed N]
//                      [--init HEADS --only done|prior|policy[,...]]   (keep HEADS, retrain the
//                      heads named, in order; policy: the policy and the done head)
//   clasp-heads joint  --config CLASP.json --data DIR --out MODEL [--heads-config FILE] [--seed N]
//                      [--threads N]   (the paper's total loss: encoders and heads in one run)
//   clasp-heads bundle --model M --heads HEADS --out MODEL   (one model file with its heads)
#pragma once

namespace CLI {
class App;
}

namespace clasp::heads {

/// Registers train, joint and bundle on `app`.
void add_heads_commands(CLI::App& app);

}  // namespace clasp::heads
