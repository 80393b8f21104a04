# The sparse GPDM fit for long contexts (docs/method.md, "Long contexts: the sparse fit"): both
# GPs on fit.inducing inducing latents, O(N M^2) an evaluation instead of O(N^3). auto keeps the
# exact fit up to 120 frames (the default 60 + 60 contexts) and goes sparse above.
fit:
  approximation: auto
  inducing: 40
