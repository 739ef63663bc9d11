#!/usr/bin/env bash
# The documented uncertainty envelope of each seed machine (docs/seeds/*.md, "Uncertainty
# envelope") as a `plcrt sweep`: friction +-30 %, moving mass +20 %, supply 5..7 bar, valve flow
# +-15 %, temperature 20..35 degC, and for the PH-LDR payload 0..0.5 kg; each range at 3 points
# (its ends and middle), every combination. Usage:
#   tools/sweep_envelope.sh DIAGRAM [sweep options, e.g. --json out.json --samples 100 --set ...]
# Prints the sweep's table (nominal, median, worst and the worst sample's parameters).
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-./build/tools/plcrt}
d=${1:?usage: sweep_envelope.sh DIAGRAM [sweep options]}
shift
# Three points per range unless the caller draws samples.
n=":3"
for a in "$@"; do [ "$a" = "--samples" ] && n=""; done
supply="supply_pressure_gauge=5 bar:7 bar$n"
temp="temperature=20 degC:35 degC$n"
case "$(basename "$d")" in
  ph_ldr_*)
    args=(--scale-range "friction=robot.static_friction,robot.coulomb_friction,robot.viscous_friction=0.7:1.3$n"
          --scale-range "mass=robot.carriage_mass,robot.platform_mass,robot.arm_mass=1:1.2$n"
          --set-range "robot.$supply"
          --scale-range "valve=robot.valve_conductance=0.85:1.15$n"
          --set-range "robot.$temp"
          --set-range "robot.payload=0 kg:0.5 kg$n") ;;
  angle_manipulator_*)
    # Its friction: the viscous shaft term of eq (2.1.1) and the cylinders' seal friction.
    args=(--scale-range "friction=plant.viscous,plant.static_friction,plant.coulomb_friction=0.7:1.3$n"
          --scale-range "mass=plant.mass=1:1.2$n"
          --set-range "plant.$supply"
          --scale-range "valve=plant.valve_conductance=0.85:1.15$n"
          --set-range "plant.$temp") ;;
  rodless_stage_*)
    # +20 % of the preset's 47 kg moving mass as extra payload.
    args=(--set-range "stage.friction_scale=0.7:1.3$n"
          --set-range "stage.payload_extra=0 kg:9.4 kg$n"
          --set-range "stage.$supply"
          --scale-range "valve=stage.valve_conductance=0.85:1.15$n"
          --set-range "stage.$temp") ;;
  parallel_platform_*)
    # drive: valves is the module's default, so a diagram that does not name drive: pressure has
    # its muscles on valves (a diagram's own `drive:` line is the only other way to set it).
    if grep -qE '^\s*drive:\s*pressure' "$d"; then
      # The muscles' pressures follow first-order lags, so the valve flow is their time constants
      # (a 15 % larger valve fills 1/1.15 as long); the model has no temperature.
      args=(--scale-range "friction=plant.cylinder_friction,plant.cylinder_viscous=0.7:1.3$n"
            --scale-range "mass=plant.plate_mass,plant.piston_mass,plant.plate_inertia=1:1.2$n"
            --set-range "plant.$supply"
            --scale-range "valve=plant.tau_muscle,plant.tau_cylinder=0.87:1.18$n")
    else
      # The muscles on their valves: the valve flow is the valves' conductance, and the gas has a
      # temperature.
      args=(--scale-range "friction=plant.cylinder_friction,plant.cylinder_viscous=0.7:1.3$n"
            --scale-range "mass=plant.plate_mass,plant.piston_mass,plant.plate_inertia=1:1.2$n"
            --set-range "plant.$supply"
            --scale-range "valve=plant.valve_conductance=0.85:1.15$n"
            --set-range "plant.$temp")
    fi ;;
  *) echo "sweep_envelope.sh: no envelope for $d (expected a diagram under diagrams/seeds/)" >&2; exit 2 ;;
esac
exec "$PLCRT" sweep "$d" "${args[@]}" "$@"
