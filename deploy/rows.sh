# Sourced by table2.sh and results.sh: the model files of Table II's trained rows, one per
# training seed (seed 1 has no suffix), and the command that trains each, so both scripts read
# and train the same files.
#   seq2seq_model SEED, seq2seq_train_command SEED   Seq2Seq, 36 epochs (24 in sessions 16-17)
#   joint_model SEED, joint_train_command SEED       joint, the negatives after 6 of 18 epochs
#   joint_full SEED                                  the joint model + prior and done head
#                                                    (joint-heads.sh)
# The commands run from the repository root.
seed_suffix() { [[ "$1" == 1 ]] || echo "-s$1"; }
seq2seq_model() { echo "$ROOT/out/seq2seq/seq2seq160k-e36$(seed_suffix "$1").model"; }
seq2seq_train_command() { echo "bash deploy/train-seq2seq.sh build-caption $1 encoder36"; }
joint_model() { echo "$ROOT/out/joint/joint160k-cur18$(seed_suffix "$1").model"; }
joint_train_command() { echo "bash deploy/train-joint.sh build-caption $1 curriculum18"; }
joint_full() { local m; m="$(joint_model "$1")"; echo "${m%.model}.full.model"; }
