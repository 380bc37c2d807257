"""OpenFOAM case templates (incident-only wave flume, full RANS chamber) and their Python builders."""
