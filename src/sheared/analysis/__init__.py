"""Analysis of run files: the derived quantities behind the paper's figures and claims."""
