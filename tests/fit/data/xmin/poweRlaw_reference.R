# Reference xmin, alpha and KS distance from R poweRlaw 0.70.6: estimate_xmin over every
# distinct value, xmax = 1e9 (no cap). Usage: Rscript poweRlaw_reference.R [--fix-pplcon] FILE...
# --fix-pplcon: poweRlaw's continuous CDF pplcon() sets cdf[q < round(xmin)] = 0, which zeroes
# the model CDF on [xmin, round(xmin)) whenever xmin has a fractional part >= 0.5 and inflates
# the KS distance there; the option replaces it by cdf[q < xmin] = 0.
suppressMessages(library(poweRlaw))
args <- commandArgs(TRUE)
fix <- "--fix-pplcon" %in% args
if (fix) {
  assignInNamespace("pplcon", function(q, xmin, alpha, lower.tail = TRUE) {
    cdf <- 1 - (q / xmin)^(-alpha + 1)
    if (!lower.tail) cdf <- 1 - cdf
    cdf[q < xmin] <- 0
    cdf
  }, ns = "poweRlaw")
}
for (f in setdiff(args, "--fix-pplcon")) {
  x <- scan(f, quiet = TRUE, comment.char = "#")
  disc <- all(x == round(x))
  m <- if (disc) displ$new(x) else conpl$new(x)
  t0 <- proc.time()[["elapsed"]]
  e <- estimate_xmin(m, xmax = 1e9)
  t <- proc.time()[["elapsed"]] - t0
  cat(sprintf("%s %s%s xmin=%.10g alpha=%.8f ks=%.8f ntail=%d seconds=%.2f\n", basename(f),
              if (disc) "discrete" else "continuous", if (fix) "(pplcon fixed)" else "",
              e$xmin, e$pars, e$gof, sum(x >= e$xmin), t))
}
