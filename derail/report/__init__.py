"""The paper's report: a layer above the studies and the figures (``derail paper``)."""
