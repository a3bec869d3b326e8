"""Slider dynamics (spec §9–§11): Newmark-β integration, 3/6-DOF slider equations of motion,
disk track profiles and burnishing, spectra, and the Ono–Yamane 2-DOF contact-slider model.

See docs/dynamics.md for the frame definitions, the derivations and the algorithms.
"""
from ..lazy import lazy_exports

# each submodule is imported on first use of one of its names: validating a dynamics workflow
# (tfc check) reads constants of slider_eom and two_dof without the sparse film solvers (tfc.lazy)
__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".film_modes": ["FilmModalResult", "film_modal_analysis"],
    ".newmark": ["NewmarkIntegrator", "NewmarkParameters", "NewmarkResult", "StepInfo", "newmark_linear"],
    ".slider_eom": ["ActuatorMotion", "disk_direction", "ModalResult", "RigidSlider", "SliderEOM", "Suspension",
                    "forced_response_1dof", "generalized_from_abs_fields", "generalized_from_point_forces",
                    "generalized_from_resultants", "jacobian_about", "modal_analysis", "offtrack_downtrack",
                    "point_jacobian"],
    ".spectra": ["Spectrum", "series_statistics", "welch_spectrum"],
    ".tracks": ["BurnishResult", "TrackProfile", "burnish_lowpass", "burnish_running_line", "load_track_csv",
                "running_line", "synthetic_track", "track_height_at", "track_height_on_grid", "waviness_track"],
    ".two_dof": ["APPROACH", "CONTACT", "ContactCharacteristic", "DiskExcitation", "FlatDisk", "OnoYamaneModel",
                 "OnoYamaneParameters", "TrackExcitation", "TwoDofResult", "Waviness"],
})
