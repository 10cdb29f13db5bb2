"""Plant factory for the bridge: a CLI name and the config -> a ``Plant``, its wind and air.

``point-mass`` is the paper's equations (``PointMassVehicle``); ``jsbsim`` is the JSBSim
glider (``sitl.plants.jsbsim_glider.JSBSimGlider``), imported only when asked. Both fly the
aircraft of ``plant.aircraft`` (``sitl.aircraft``: the albatross by default): the point mass
its XML's mass, area and polar, both its vehicle's held CL and CL schedule (``plant.CL`` and
``plant.CL_schedule``'s numbers override them when given).
Both fly the config's air (``sitl.air``: wind schedule and direction, turbulence, gusts);
``disturbance_record`` is what a run's report keeps of it and of the sensors.
"""

from __future__ import annotations

from typing import Any

from sitl.air import AirSpec, air_spec_from_config
from sitl.bridge.sensors import SensorSpec
from sitl.plants.base import InitialState, Plant
from sitl.autopilot.cl_schedule import CLSchedule
from sitl.aircraft import Aircraft, aircraft
from sitl.wind import WindProfile, make_wind

PLANTS = ("point-mass", "jsbsim")
WINDS = ("logistic", "log")


def make_wind_from_config(name: str, config: dict[str, Any]) -> WindProfile:
    return make_wind(name, **config["wind"][name])


def aircraft_from_config(plant_cfg: dict[str, Any]) -> Aircraft:
    """The aircraft of ``plant.aircraft`` (sitl/aircraft.py)."""
    return aircraft(plant_cfg["aircraft"])


def held_CL(plant_cfg: dict[str, Any]) -> float:
    """``plant.CL``, or the aircraft's held CL when it is null."""
    CL = plant_cfg["CL"]
    return aircraft_from_config(plant_cfg).CL if CL is None else CL


def cl_schedule_from_config(plant_cfg: dict[str, Any]) -> CLSchedule | None:
    """``plant.CL_schedule`` when enabled, each null number the aircraft's own schedule's."""
    sched = plant_cfg["CL_schedule"]
    if not sched["enabled"]:
        return None
    own = aircraft_from_config(plant_cfg).vehicle.CL_schedule
    given = {"slope": sched["slope"], "above_mps": sched["above_mps"], "CL_min": sched["CL_min"]}
    return CLSchedule(**{k: getattr(own, k) if v is None else v for k, v in given.items()})


def physics_dt(name: str, config: dict[str, Any]) -> float:
    section = "jsbsim" if name == "jsbsim" else "point_mass"
    return 1.0 / config["plant"][section]["physics_rate_hz"]


def air_from_config(name: str, wind: WindProfile, config: dict[str, Any]) -> AirSpec:
    """The air of the config's ``wind_schedule``, ``turbulence`` and ``gusts`` for plant ``name``."""
    return air_spec_from_config(wind, config, physics_dt(name, config))


def make_plant(name: str, wind: WindProfile, config: dict[str, Any]) -> Plant:
    if name not in PLANTS:
        raise ValueError(f"unknown plant {name!r}; choose one of {list(PLANTS)}")
    initial = InitialState(**config["initial"])
    plant_cfg = config["plant"]
    schedule = cl_schedule_from_config(plant_cfg)
    air = air_from_config(name, wind, config)
    if name == "point-mass":
        from sitl.plants.point_mass_vehicle import PointMassVehicle

        section = plant_cfg["point_mass"]
        params = aircraft_from_config(plant_cfg).glider_params(held_CL(plant_cfg))
        return PointMassVehicle(wind, initial, params, dt=physics_dt(name, config),
                                bank_time_constant=section["bank_time_constant_s"], CL_schedule=schedule, air=air)
    from sitl.plants.jsbsim_glider import JSBSimGlider

    return JSBSimGlider(wind, initial, dt=physics_dt(name, config), CL_target=held_CL(plant_cfg),
                        aircraft=plant_cfg["aircraft"],
                        latitude_deg=config["home"]["lat_deg"], longitude_deg=config["home"]["lon_deg"],
                        CL_schedule=schedule, air=air)


def sensor_spec_from_config(config: dict[str, Any]) -> SensorSpec:
    return SensorSpec.from_config(config["sensors"])


def disturbance_record(name: str, wind_name: str, config: dict[str, Any]) -> dict[str, Any]:
    """The realisation of the air and the sensors a validated bridge config flies (seeds,
    intensities, the spec's scales, the schedule, the gusts, every sensor error): what a
    report stores so the flight can be replayed exactly."""
    air = air_from_config(name, make_wind_from_config(wind_name, config), config)
    sensors = sensor_spec_from_config(config)
    return dict(air.record(), plain_air=air.plain, sensors=dict(sensors.record(), preset=config["sensors"]["preset"],
                                                              perfect=sensors.perfect))
