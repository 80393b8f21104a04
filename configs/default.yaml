# lsopa default configuration: every key, with its default and its meaning.
# A config file passed with --config may set any subset of these keys; the others keep the values
# below. An unknown key, a wrong type or a list of the wrong length is an error naming the key.
# Each stage reads only its own section(s) (refit also reads `fit`), and records them in its artifact.
# The fit runs only for a method that uses the model (lsopa, linear, random); for a pose method
# (continuation, hermite, slerp) it is skipped and reads only solve.method.

ingest:
  # The cgspeed CMU BVH conversions add a T-pose as frame 1; the DAZ ones then ease in over four
  # frames and overshoot over three more (8 set-up frames in all, checked against the ASF/AMC
  # capture of the same takes). These are detected from the joints' frame-to-frame steps against
  # the clip's own typical step and dropped with a warning; true keeps them.
  keep_tpose: false

init:
  # Frame rate the model works at (CMU is 120 fps; cost grows with N^3, so fit at 30).
  model_fps: 30.0
  # Context windows, in frames at model_fps: the last context_a frames of A and the first
  # context_b frames of B are what the GPDM learns (N = context_a + context_b latents).
  context_a: 60
  context_b: 60
  # Latent dimension q (the paper uses 3).
  q: 3

fit:
  # Weight of the dynamics term: a number (1 = plain GPDM), or balanced (= D/q, Wang et al.'s
  # B-GPDM, smoother latent trajectories).
  lambda: 1.0
  # The two kernels, by name (docs/method.md section 2):
  #   rbf         exp(-p1/2 |x-x'|^2) + delta/p2                       2 parameters
  #   rbf_linear  p1 exp(-p2/2 |x-x'|^2) + p3 x^T x' + delta/p4        4 parameters
  # dynamics_kernel is K_X (the latent dynamics x_t -> x_t+1, parameters alpha), observation_kernel
  # is K_Y (the pose map, parameters beta); alpha and beta must list that kernel's parameters.
  # A config that names a kernel but leaves out its alpha (or beta) starts from that kernel's own
  # presets (rbf: 1, e; rbf_linear: the values below).
  # A model fitted with other kernels than these defaults records them in its artifact.
  dynamics_kernel: rbf_linear
  observation_kernel: rbf
  # Kernel presets (initial values). Dynamics kernel (rbf_linear)
  #   K_X = alpha1 exp(-alpha2/2 |x-x'|^2) + alpha3 x^T x' + delta/alpha4
  alpha: [0.9, 1.0, 0.1, 2.718281828459045]
  # Pose-map kernel (rbf)  K_Y = exp(-beta1/2 |x-x'|^2) + delta/beta2
  beta: [1.0, 2.718281828459045]
  # Initial per-feature scale w_m, and the width kappa of its Gaussian prior.
  w: 1.0
  kappa: 1000.0
  # [low, high] bounds on every hyperparameter of a group during the fit. They give the MAP
  # problem a minimum: unbounded (or at the reference code's [1e-6, 1e6]) the dynamics noise
  # precision alpha4 runs off to ~1e6-1e8 and beta1 (the inverse kernel width) to thousands on
  # real CMU windows while the objective keeps creeping down: a model that interpolates its
  # frames and nothing between them. 1e3 caps the noise at ~3% of the latents' spread.
  bounds:
    alpha: [1.0e-3, 1.0e+3]
    beta: [1.0e-3, 1.0e+3]
    w: [1.0e-3, 1.0e+3]
  # What the fit optimises.
  #   fixed: the latents X and the scales w, with the kernels held at the presets alpha and beta
  #          above (the paper's fixed kernel presets). This has an optimum and L-BFGS-B reaches
  #          it: on every case of the CMU suite the fit stops on the gtol test.
  #   map:   the paper-faithful plain MAP over X, w, alpha and beta together. It has no interior
  #          optimum on real CMU windows: alpha4 and beta2 run to the upper bound and the
  #          objective keeps creeping down, so the fit ends on max_iter at an iterate that depends
  #          on the cap and on the bounds (and rounding can move it). Kept for the comparison.
  kernels: fixed
  # L-BFGS-B iteration cap, and the convergence test: stop when the projected gradient's largest
  # component is below gtol. With kernels: fixed the test is met long before the cap (which only
  # guards against a runaway); the artifact records which stop happened.
  max_iter: 3000
  gtol: 1.0e-3
  # How the fit evaluates the GPDM's two GPs (docs/method.md, "Long contexts: the sparse fit"):
  #   exact   the full N x N kernels, O(N^3) an evaluation (about 2 s a fit at N = 120, a minute
  #           at N = 600).
  #   sparse  both GPs under the DTC approximation on `inducing` inducing latents, O(N M^2) an
  #           evaluation (N = 600: about 4 s a fit against 63-80). The inducing latents are the
  #           latents of evenly spaced frames of each clip (its first and last included), shared
  #           out in proportion to the clips' lengths; they move with the latents. The model
  #           records the count, and the refit uses the same approximation. With inducing >= N
  #           the fit is exact.
  #   auto    sparse when the fit has more than 120 frames (context_a + context_b), else exact.
  # The map from latents to poses is the exact GP on all N latents either way.
  approximation: exact
  inducing: 40

solve:
  # N': transition frames at model_fps (15 at 30 fps = 0.5 s), at most 10 s. --frames overrides it.
  # auto: the length from what the transition must cover (transition/length.py): the longest of
  # the pose change at the clips' own joint speed, the change of the root's travel velocity and
  # the turn between their travel directions, within 0.3-3 s; solve reports it on stderr. With
  # auto, l and theta must be schedules (a list needs N' in advance).
  frames: 15
  # The transition method (every one is listed by `lsopa blend --help`):
  #   continuation  (default) velocity-matched Hermite bent toward a phase-aligned continuation
  #                 of A and B where the clips repeat near their seams; the best on the CMU
  #                 gap-filling suite at both gap lengths (docs/results.md)
  #   hermite       velocity-matched cubic Hermite of joint rotations and root (no model)
  #   slerp         joint rotations slerped, root linear (no model)
  #   lsopa         the paper's method: the constrained GPDM latent path (l, theta, C below)
  #   linear        the paper's LI baseline; random: its RI baseline (seeded)
  #   inertialization  switch to B and decay the offset from A with a quintic (Bollo, GDC 2018;
  #                 no model; the offset's decay time below)
  #   dead_blending A carried on with a velocity decaying at a half-life, cross-faded into B by a
  #                 smoothstep (Holden 2023; no model; the half-life below)
  method: continuation
  # l(i), i = 1..N': how far latent i bows out of the straight line a -> b, in units of the
  # step |b - a|/(N'+1) (constraint 20). A list of N' numbers, or a schedule:
  #   {schedule: sine, peak: p}      p sin(pi i/(N'+1))  (no bow at the ends, most in the middle)
  #   {schedule: constant, value: v}
  l: {schedule: sine, peak: 2.0}
  # theta(i), degrees: the bow's direction may be at most theta(i) from C (constraint 21).
  # A list of N' numbers or a schedule as for l. 180 or more lets it point anywhere.
  theta: {schedule: constant, value: 45.0}
  # C: the preferred bow direction (q numbers, projected onto the plane through a normal to
  # b - a), or auto: the direction a velocity-matched curve would bow toward (A's exit latent
  # velocity minus B's entry latent velocity, projected onto that plane).
  C: auto
  # Seed of the random (RI) method.
  seed: 0
  # A folder of clips of A's skeleton (found as `lsopa pairs` finds them) whose frames a long
  # continuation transition (1.25 s or more) may also use; its motion graph is cached
  # ($LSOPA_CACHE, else ~/.cache/lsopa). `lsopa blend --library DIR` sets it. null: A and B only.
  library: null
  # Exit and entry search (--search [SECONDS]; pose methods only): null = leave A at its last
  # frame and enter B at its first; a number of seconds (at most 10) = choose A's exit within its
  # last SECONDS and B's entry within B's first SECONDS among the pairs of frames that match best
  # (transition/matching.py: joint positions after a 2-D alignment of heading and ground
  # position, joint velocities, feet planted or not; for a transition of N' frames the poses
  # compared are A's carried on and B's run back each half of it): the best-matching of up to 4
  # whose finished transition is no worse than the one at the clips' ends on every animator
  # measure and within every limit that one meets (transition/cut_choice.py), else the ends,
  # which is why a searching solve records the export section too. A's frames after the exit and
  # B's before the entry are left out of the output. A transition continuation makes of the
  # clips' own frames (1.25 s and longer: the motion graph, which picks its own joins) keeps A's
  # last and B's first frame. solve reports the chosen frames and the cost on stderr; the
  # transition artifact and `lsopa table` record them.
  search: null
  # inertialization: how long the offset from A takes to decay (seconds; null = the whole
  # transition, which must in any case end on B's first frame, so a longer time is cut to it).
  # Shorter = B's pose reached sooner, then held (B run back along its entry velocity).
  inertialization_s: null
  # dead_blending: the half-life (seconds) of A's exit velocity as A is carried on. 0.1 s carries
  # A's motion on for at most 0.14 s worth of it (half-life / ln 2): a swinging limb finishes its
  # swing instead of stopping dead, and does not run on past the range the clip moves in (a
  # walking stride's swing lasts about 0.4 s).
  dead_blending_half_life_s: 0.1

refit:
  # L-BFGS-B iteration cap of the paper's step 4 (GPDM refit on [A; transition; B]); 0 skips it.
  # The refit uses the fit's kernels setting and gtol and, like it, stops on gtol before the cap.
  max_iter: 3000

export:
  # How the decoded transition is made to meet A's last and B's first real frame (the GP mean
  # misses both a little): velocity = a cubic correction that also matches the clips' own speed
  # at both ends (this tool's addition: on the CMU gap-filling suite it cuts LSOPA's mean error
  # by a fifth); linear = only the positions, blended linearly.
  seam: velocity
  # Finish every method's transition (in blend and in evaluate): joints kept within the clips'
  # range, a floating body lowered onto its feet, a foot planted at A's end kept until it must
  # lift, a foot planted at B's start landed where B has it, contacts inside the transition held
  # still (two-bone leg IK, smooth release), gliding feet lifted into steps, and no foot point
  # under A's ground. false writes the method's frames as they are.
  feet: true
  # Decimal places of the BVH channel values written (1 to 10).
  precision: 6
