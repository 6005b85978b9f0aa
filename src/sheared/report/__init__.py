"""The reproduction report: the claims table and ``paper/numbers.tex`` (:mod:`.numbers`)."""
