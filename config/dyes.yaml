# The dye library: spectra as single Gaussian bands (peak and full width at half
# maximum, in nm), relative brightness (extinction x quantum yield, fluorescein = 1),
# the usual laser line and emission band. Typical values from the vendors' spectra.
dyes:
  CMFDA:
    aliases: [CellTracker Green]
    excitation: {peak_nm: 492, fwhm_nm: 35}
    emission: {peak_nm: 517, fwhm_nm: 40}
    brightness: 0.8
    laser_line_nm: 488
    emission_band_nm: [500, 550]
  Texas Red:
    aliases: [TexasRed, Sulforhodamine 101]
    excitation: {peak_nm: 596, fwhm_nm: 40}
    emission: {peak_nm: 615, fwhm_nm: 40}
    brightness: 0.9
    laser_line_nm: 561
    emission_band_nm: [600, 660]
  DAPI:
    excitation: {peak_nm: 358, fwhm_nm: 50}
    emission: {peak_nm: 461, fwhm_nm: 70}
    brightness: 0.3
    laser_line_nm: 405
    emission_band_nm: [420, 480]
  FITC:
    aliases: [Fluorescein]
    excitation: {peak_nm: 495, fwhm_nm: 30}
    emission: {peak_nm: 519, fwhm_nm: 35}
    brightness: 1.0
    laser_line_nm: 488
    emission_band_nm: [500, 550]
  Alexa 488:
    aliases: [Alexa Fluor 488, AF488]
    excitation: {peak_nm: 499, fwhm_nm: 30}
    emission: {peak_nm: 520, fwhm_nm: 35}
    brightness: 1.1
    laser_line_nm: 488
    emission_band_nm: [500, 550]
  Alexa 568:
    aliases: [Alexa Fluor 568, AF568]
    excitation: {peak_nm: 578, fwhm_nm: 35}
    emission: {peak_nm: 603, fwhm_nm: 40}
    brightness: 1.0
    laser_line_nm: 561
    emission_band_nm: [580, 640]
  Cy5:
    excitation: {peak_nm: 649, fwhm_nm: 35}
    emission: {peak_nm: 666, fwhm_nm: 35}
    brightness: 1.2
    laser_line_nm: 640
    emission_band_nm: [655, 720]
