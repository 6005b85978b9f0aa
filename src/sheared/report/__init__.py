"""The reproduction report: the claim rules (:mod:`.claims`) over the numbers read from the
products (:mod:`.results`), written as ``paper/numbers.tex`` (:mod:`.numbers`) and as CSV
(:mod:`.claims_csv`); the LaTeX build (:mod:`.latex`)."""
