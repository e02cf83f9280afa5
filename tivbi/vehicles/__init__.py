"""Linear multibody vehicles: specs, matrices, modes, presets and travel.

from tivbi.vehicles import load_vehicle, VehicleRun, kmh_to_m_s
truck = load_vehicle("truck-3d-table4")      # 7 DOF, paper Table 4
truck.M, truck.C, truck.K, truck.static_wheel_loads_n, truck.mode_table()
run = VehicleRun(truck, kmh_to_m_s(60), lane_y_m=1.75, start_x_m=-20.0)
x, y = run.wheel_positions([0.0, 0.5])       # m
"""

from tivbi.vehicles.model import GRAVITY_M_S2, Vehicle, VehicleMode
from tivbi.vehicles.presets import load_spec, load_vehicle, preset_names
from tivbi.vehicles.spec import AxleSpec, VehicleSpec
from tivbi.vehicles.travel import Traffic, VehicleRun, kmh_to_m_s

__all__ = [
    "GRAVITY_M_S2",
    "AxleSpec",
    "Traffic",
    "Vehicle",
    "VehicleMode",
    "VehicleRun",
    "VehicleSpec",
    "kmh_to_m_s",
    "load_spec",
    "load_vehicle",
    "preset_names",
]
