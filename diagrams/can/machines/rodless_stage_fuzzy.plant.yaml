# The stage of diagrams/seeds/rodless_stage_fuzzy.yaml (seed 002), its `stage` module.
type: emulator.cylinder
preset: origa_p210_1200
valve: current5
initial_position: 0.0833333333333
encoder_resolution: 20 um
