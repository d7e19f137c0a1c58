// clasp-eval-aux: the auxiliary heads' command line (models/caption/aux_cli.h).
#include "models/caption/aux_cli.h"

int main(int argc, char** argv) { return clasp::caption::run_aux_cli(argc, argv, "clasp-eval-aux"); }
