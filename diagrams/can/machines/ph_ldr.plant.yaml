# The PH-LDR of seed 000 as the node emulator runs it: the same plant module and parameters as
# diagrams/seeds/ph_ldr_star.yaml's in-process `robot` (docs/seeds/ph_ldr.md), so a run over CAN
# differs from the in-process one only by what the bus does.
type: emulator.ph_ldr
temperature: 24 degC
seed: 1
