"""The quantities a deformation (bonding-free) run reports, in order: no imports, so the
campaign's task table and the accuracy-cost study name the same ones without loading the FE."""

#: ``csrom.impact.bonding.simulate(..., bonding=False)`` output keys stored per DR run
DEFORMATION_QUANTITIES = (
    "dr",
    "flattening",
    "height_over_d",
    "splat_width_over_d",
    "crater_depth_over_d",
    "max_peeq",
    "max_temperature_K",
    "rebound_velocity_m_s",
)
