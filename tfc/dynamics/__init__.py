"""Slider dynamics (spec §9–§11): Newmark-β integration, 3/6-DOF slider equations of motion,
disk track profiles and burnishing, spectra, and the Ono–Yamane 2-DOF contact-slider model.

See docs/dynamics.md for the frame definitions, the derivations and the algorithms.
"""
from .film_modes import FilmModalResult, film_modal_analysis
from .newmark import NewmarkIntegrator, NewmarkParameters, NewmarkResult, StepInfo, newmark_linear
from .slider_eom import (ActuatorMotion, ModalResult, RigidSlider, SliderEOM, Suspension, disk_direction,
                         forced_response_1dof, generalized_from_abs_fields,
                         generalized_from_point_forces, generalized_from_resultants,
                         jacobian_about, modal_analysis, offtrack_downtrack, point_jacobian)
from .spectra import Spectrum, series_statistics, welch_spectrum
from .tracks import (BurnishResult, TrackProfile, burnish_lowpass, burnish_running_line,
                     load_track_csv, running_line, synthetic_track, track_height_at,
                     track_height_on_grid, waviness_track)
from .two_dof import (APPROACH, CONTACT, ContactCharacteristic, DiskExcitation, FlatDisk,
                      OnoYamaneModel, OnoYamaneParameters, TrackExcitation, TwoDofResult, Waviness)

__all__ = [
    "FilmModalResult", "film_modal_analysis",
    "NewmarkIntegrator", "NewmarkParameters", "NewmarkResult", "StepInfo", "newmark_linear",
    "ActuatorMotion", "disk_direction", "ModalResult", "RigidSlider", "SliderEOM", "Suspension",
    "forced_response_1dof", "generalized_from_abs_fields", "generalized_from_point_forces",
    "generalized_from_resultants", "jacobian_about", "modal_analysis", "offtrack_downtrack",
    "point_jacobian", "Spectrum", "series_statistics", "welch_spectrum", "BurnishResult",
    "TrackProfile", "burnish_lowpass", "burnish_running_line", "load_track_csv", "running_line",
    "synthetic_track", "track_height_at", "track_height_on_grid", "waviness_track", "APPROACH",
    "CONTACT", "ContactCharacteristic", "DiskExcitation", "FlatDisk", "OnoYamaneModel",
    "OnoYamaneParameters", "TrackExcitation", "TwoDofResult", "Waviness",
]
