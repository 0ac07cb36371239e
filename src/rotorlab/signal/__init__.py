"""Signal processing for crack diagnosis: spectra, STFT, order tracking, full spectrum, synchrosqueezing.

Everything takes numpy arrays and a sampling rate [Hz] and returns frozen result dataclasses with axes and
units; nothing here plots. Names are imported on first use (ssqueezepy only when a transform needs it); import
from the defining modules (``rotorlab.signal.spectrum`` ...) for static typing.
"""

from rotorlab._lazy import attach

_EXPORTS = {
    **dict.fromkeys(
        ["KeyphasorMarks", "angle_from_marks", "keyphasor_from_pulses", "keyphasor_marks"], "rotorlab.signal.keyphasor"
    ),
    **dict.fromkeys(
        ["AngleDomainSignal", "FilteredOrbit", "OrderTrack", "filter_orbit", "order_track", "resample_to_angle"],
        "rotorlab.signal.order_tracking",
    ),
    **dict.fromkeys(
        ["FullSpectrum", "SpectralPeaks", "Spectrum", "amplitude_spectrum", "find_peaks", "full_spectrum"],
        "rotorlab.signal.spectrum",
    ),
    **dict.fromkeys(["Spectrogram", "Waterfall", "spectrogram", "waterfall"], "rotorlab.signal.stft"),
    **dict.fromkeys(
        ["IFOscillation", "Ridge", "Synchrosqueezed", "fast_ridge", "if_mean_range", "ssq_ridge", "synchrosqueeze"],
        "rotorlab.signal.synchrosqueeze",
    ),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
