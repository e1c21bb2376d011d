"""The paper's results: Figures 2-12 (:mod:`.figures` for 9-12), their plots
(:mod:`.plots`, all matplotlib) and the report (:mod:`.report`: summary.json, index.html)."""
