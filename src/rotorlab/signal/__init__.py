"""Signal processing for crack diagnosis (spectra, STFT, order tracking, synchrosqueezing)."""
