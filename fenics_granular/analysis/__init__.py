"""Post-processing of fields: localization (acoustic tensor) and shear-band detection."""
