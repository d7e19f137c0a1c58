# Sourced by the table scripts (table3.sh, heads-seeds.sh): the one summary they print.
#   mean_sd    numbers on stdin (whitespace-separated JSON numbers) -> "mean ± sd", one decimal,
#              sample sd (0 for a single number)
mean_sd() {
  jq -s -r '(add / length) as $m
    | (if length > 1 then ((map((. - $m) * (. - $m)) | add) / (length - 1) | sqrt) else 0 end) as $sd
    | "\($m * 10 | round / 10) ± \($sd * 10 | round / 10)"'
}
