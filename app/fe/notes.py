"""The FE page's texts: the introduction and the "what to look for" note of every view (Markdown, KaTeX-free)."""

from __future__ import annotations

INTRO = (
    "A finite-element rotor on flexible, damped supports after Mehralian, Firouz-Abadi & Yousefi (paper 001): "
    "by default the aluminium shaft of their Table 1 (L = 1.2 m, D = 50 mm, 12 Euler-Bernoulli elements, "
    "supports k = 1e5 N/m, c = 20 N s/m, 3 g unbalance at 25 mm at mid-span). Set a crack depth a/D > 0 to "
    "crack it. The Campbell diagram, the unbalance response and the mode shape follow the sliders at once; the "
    "run-up and its analysis are recomputed when a slider is released. Every Bokeh plot has a save tool (PNG) "
    "in its toolbar; the 3D views have Plotly's camera button."
)
CAMPBELL = r"""
**What to look for.** Each curve is a damped natural frequency f = Im(λ)/2π of the rotor at spin speed Ω,
from the quadratic eigenproblem (λ²M + λ(C + ΩG) + K)φ = 0 (paper 001, eq. 20). The gyroscopic matrix G
splits each pair into a forward whirl (rising, solid) and a backward whirl (falling, dashed). Where a branch
crosses a line f = hΩ/60 (1X, 2X, 3X) the rotor has a critical speed (diamonds): 1X by unbalance, 2X and 3X
by the breathing crack and gravity. Stiffer supports raise the low, support-dominated modes; anisotropic
supports (kyy ≠ kxx) split each X/Y pair. A crack lowers the bending frequencies (here frozen open at shaft
angle 0) and, with the healthy rotor overlaid (faint), the shift of the first critical speed is its
signature; red bands would mark speeds with an unstable mode.
"""
BODE = r"""
**What to look for.** The steady response X(t) = Re(x e^{iΩt}) to the unbalance force mεΩ² at the output node
of the uncracked rotor: the amplitude peaks at the 1X critical speeds of the Campbell diagram and the phase of
X lags by 90° there and by ~180° above. Support damping c lowers and widens the peak; with c = 0 the peak is
unbounded. A linear harmonic solution has no breathing crack, so the crack's effect shows in the run-up below.
"""
RUNUP = r"""
**What to look for.** The rotor is driven through its critical speed with gravity and its crack breathing
(HHT-α time integration of M q'' + (C + Ω G) q' + K(Φ) q = f(t) on 12 modes plus static corrections). With
the prescribed ramp Ω = Ω₀ ± αt; with the motor, J Φ'' = T(Φ') - Q(unbalance reaction), and the speed
trace shows whether the rotor gets through. The envelope is the orbit radius at the output node per
revolution: in a run-up it peaks just **after** the 1X critical speed (in a run-down just before), lower the
faster the passage. A crack adds 2X and 3X peaks at 1/2 and 1/3 of the critical speed and lowers the main
one; the dashed curve is the healthy rotor.
"""
DRIVE = r"""
**What to look for.** The spin speed Ω(t) of the run. A prescribed ramp is a straight line. A motor of stall
torque T₀ and line T = T₀(1 - Ω/Ω_end) accelerates the polar inertia J; near the critical speed the unbalance
whirl draws power from the drive (the reaction torque m ε (X'' sin Φ - Y'' cos Φ)), the speed stalls there and,
with too little torque, stays **captured** at the critical speed: the Sommerfeld effect (paper 001, Figs. 5-6).
"""
SHAFT = r"""
**What to look for.** Left: the whole shaft at the instant of the largest deflection at the output node,
X (vertical, gravity down) and Y along the axis z, nodes marked. Right: the chosen mode at the chosen speed,
Re(φ e^{iωt}) drawn at eight phases ωt of one period (the whirl orbit of every node), from
(λ²M + λ(C + ΩG) + K)φ = 0. Drag to rotate; the camera is kept when the data change, and the camera button
saves a PNG. On soft supports the lowest modes are near-rigid bounce and rocking of the shaft on its supports;
stiff supports leave the bending shapes.
"""
SPECTROGRAM = r"""
**What to look for.** The short-time Fourier transform |X(t, f)| of the vertical displacement (0.2 s Hann
window, 20 log₁₀(|X| / 1 µm)) with the order lines f = hΩ(t)/2π. The 1X line lights up where it crosses the
first natural frequency (the resonance); the free vibration left by the passage continues along the natural
frequency (a horizontal ridge). A breathing crack adds energy on the 2X and 3X lines, strongest where they
cross the natural frequency at 1/2 and 1/3 of the critical speed.
"""
ORDERS = r"""
**What to look for.** Computed order tracking: the record is resampled at equal steps of the shaft angle Φ and
each block of two revolutions is fitted by x ≈ Σ_h |P_h| cos(hΦ + φ_h) (h = 0, 1, 2, 3), the phase referred
to the keyphasor Φ = 0. The 1X amplitude peaks at the critical speed while its phase falls by ~180°; the polar
plot traces the resonance as a loop. Compared with the healthy rotor (dashed), a crack raises 2X (and 3X), with
its own peak near half the critical speed: the classic crack signature.
"""
WATERFALL = r"""
**What to look for.** Amplitude spectra |X(f)| of 0.2 s blocks centred where the run reaches each of a series of
speeds, stacked along the speed axis, with the 1X/2X/3X lines (dashed, on the floor). Peaks that follow an
order line are forced responses; peaks at a fixed frequency are natural frequencies excited by the passage.
"""
FULL = r"""
**What to look for.** The FFT of the complex orbit z = X + iY over the last revolutions at the end speed: each
line is a circular whirl r e^{i2πft}, forward (f > 0, with the spin) or backward (f < 0). Unbalance on
isotropic supports whirls forward at 1X; anisotropic supports make elliptical orbits, which add a backward
1X line (ellipse of semi-axes a, b: (a + b)/2 forward, (a - b)/2 backward). A crack adds ±2X.
"""
ORBIT = r"""
**What to look for.** The orbit of the output node over the last revolutions at the end speed, raw (with the
static sag) or filtered to one order by angle-domain demodulation (x_h = Re(P_h(t) e^{ihΦ})). The red dots are
the keyphasor marks (Φ = 0): on the 1X orbit they sit at one phase (the 1X phase of the Bode plot) and the
orbit is traced from the dot in the whirl direction; the 2X orbit is traced twice per revolution, two loops
between marks, and grows with the crack. With the healthy rotor overlaid (dashed) for comparison.
"""
STABILITY = r"""
**What to look for.** With a breathing crack the stiffness K(Φ) of the cracked element repeats every
revolution, so M q'' + (C + ΩG) q' + K(Ωt) q = 0 has periodic coefficients. Floquet theory: the motion over one
period T = 2π/Ω is q(T) = Φ(T) q(0) (the monodromy matrix), and the rotor is stable when every multiplier μ of
Φ(T) has |μ| < 1. Colour: the growth rate ln|μ|max / T (blue decays, red grows); crosses mark unstable cells,
the dashed line is the current depth. Support damping usually keeps the whole map stable; set c = 0 and deep
cracks to see the parametric-instability tongues near 2Ω = ω. **Cost:** 24 speeds x 6 depths on 4 Ritz modes
and 48 steps per revolution take ~30 ms (the step exponentials and their product in one compiled pass); the map
is computed off the event loop when its inputs (supports, crack position and model, top speed) change, not the
depth.
"""
