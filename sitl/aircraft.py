"""The aircraft the SITL can fly, each number from one place: the JSBSim XML, or the vehicle's table.

An aircraft is a JSBSim model in ``jsbsim_models/aircraft/<name>/<name>.xml`` and a simulated
vehicle around it (its inner loops' settings, the lift coefficient its pitch loop holds and its
CL schedule). Both plants fly the same aircraft:

- the airframe's numbers (mass, wing area, span, the drag polar CD = CD0 + K CL^2) are read from
  the XML, once (``airframe_numbers``): the point mass flies exactly what JSBSim flies;
- what the XML cannot say, the vehicle's, is ``VEHICLES`` here: the CL held, the CL schedule the
  soaring scenarios switch on (``plant.CL_schedule.enabled``), and the inner-loop settings
  that differ from ``sitl.autopilot.InnerLoopConfig``'s defaults (the albatross's): the lift
  curve the CL hold inverts, the stall margin, the aileron-rudder interconnect.

The bridge chooses one with ``plant.aircraft`` (``sitl.bridge.plants``); ``aircraft(name)`` is
the whole record. Pure: the XML is parsed with ElementTree, JSBSim itself is not loaded.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from companion.flight_model import GliderParams
from jsbsim_models.root import ALBATROSS, aircraft_file
from sitl.autopilot.cl_schedule import CLSchedule

FT = 0.3048  # m per ft
LB = 0.45359237  # kg per lb

_LENGTH = {"M": 1.0, "FT": FT}
_AREA = {"M2": 1.0, "FT2": FT * FT}
_MASS = {"KG": 1.0, "LBS": LB}


@dataclass(frozen=True)
class Vehicle:
    """The simulated vehicle around an airframe: what its own loops do (not in the XML)."""

    CL: float  # the lift coefficient its pitch loop holds
    CL_schedule: CLSchedule  # how it unloads the wing at speed, when a scenario switches it on
    loop_options: Mapping[str, float] = field(default_factory=dict)  # InnerLoopConfig.from_options names
    source: str = ""  # where the numbers come from


#: The albatross: the paper's CL 1.5 and the soaring scenarios' schedule (sitl/bridge/default.yaml until
#: the table existed); its loops are InnerLoopConfig's defaults.
#: ds3m: CL 0.95 (near its best L/D, CL* = sqrt(CD0 / K) = 0.93; 0.30 below CLmax 1.25, as the albatross's
#: 1.5 is 0.30 below 1.80). Its schedule is the albatross's in units of the 1-g speed at the held CL
#: (V1 = 11.81 m/s albatross, 12.98 m/s ds3m), so both fly the same load factor against V / V1:
#: above = 18.7475 x 12.98 / 11.81 = 20.60 m/s, slope = 0.1473 (0.95 / 1.5)(11.81 / 12.98) = 0.0849 CL per
#: m/s, CL_min = 0.4268 x 0.95 / 1.5 = 0.2703. Loops: its lift curve (zero-lift alpha -2.6 deg, CL_alpha
#: 5.5), alpha_max 0.165 rad (0.045 below the alpha of CLmax, as the albatross's 0.235 is below its
#: 0.28), the interconnect that cancels its Cn_da: 0.0438 / 0.052 = 0.84 (the albatross's
#: 0.038 / 0.059 = 0.64); Cn_p's feed-forward, 0.3, is the same for both ((1/8)(b / 2 V_ref) / |Cn_dr|).
VEHICLES: Mapping[str, Vehicle] = MappingProxyType({
    ALBATROSS: Vehicle(1.5, CLSchedule(0.1473, 18.7475, 0.4268), {}, "the paper's glider (docs/jsbsim.md)"),
    "ds3m": Vehicle(0.95, CLSchedule(0.0849, 20.60, 0.2703),
                    {"alpha_zero_lift": -0.0454, "alpha_max": 0.165, "aileron_to_rudder": 0.84},
                    "3 m, 5 kg RC dynamic-soaring glider (docs/jsbsim.md, 'The second airframe')"),
})
NAMES = tuple(VEHICLES)


@dataclass(frozen=True)
class AirframeNumbers:
    """What the JSBSim XML says of the airframe, in SI units."""

    mass_kg: float
    wing_area_m2: float
    span_m: float
    CD0: float
    K: float

    @property
    def aspect_ratio(self) -> float:
        return self.span_m ** 2 / self.wing_area_m2


@dataclass(frozen=True)
class Aircraft:
    name: str
    airframe: AirframeNumbers
    vehicle: Vehicle

    @property
    def CL(self) -> float:
        return self.vehicle.CL

    def glider_params(self, CL: float | None = None) -> GliderParams:
        """The point mass of this airframe (the paper's rho and g), holding ``CL`` (default: the vehicle's)."""
        a = self.airframe
        return GliderParams(mass=a.mass_kg, wing_area=a.wing_area_m2, CD0=a.CD0, K=a.K,
                            CL=self.vehicle.CL if CL is None else CL)

    def one_g_airspeed(self, CL: float | None = None) -> float:
        p = self.glider_params(CL)
        return math.sqrt(2.0 * p.mass * p.g / (p.rho * p.wing_area * p.CL))


def _unit_value(element: ET.Element | None, units: Mapping[str, float], what: str) -> float:
    if element is None or element.text is None:
        raise ValueError(f"the JSBSim XML has no {what}")
    unit = (element.get("unit") or "").upper()
    if unit not in units:
        raise ValueError(f"{what}: unit {unit!r} not one of {sorted(units)}")
    return float(element.text) * units[unit]


def drag_polar(root: ET.Element) -> tuple[float, float]:
    """(CD0, K) of a drag axis written D = qbar S (CD0 + K CL CL) on ``aero/function/CL``; else ValueError."""
    for function in root.iter("function"):
        if function.get("name") != "aero/force/drag":
            continue
        product = function.find("product")
        total = product.find("sum") if product is not None else None
        if total is not None and len(total) == 2 and total[0].tag == "value" and total[1].tag == "product":
            k_term = total[1]
            values = [e for e in k_term if e.tag == "value"]
            props = [(e.text or "").strip() for e in k_term if e.tag == "property"]
            if len(values) == 1 and props == ["aero/function/CL", "aero/function/CL"]:
                return float(total[0].text), float(values[0].text)
        raise ValueError("aero/force/drag is not qbar S (CD0 + K CL^2) on aero/function/CL")
    raise ValueError("the JSBSim XML has no aero/force/drag function")


@functools.cache
def airframe_numbers(name: str) -> AirframeNumbers:
    """Mass, wing area, span and polar of ``jsbsim_models/aircraft/<name>/<name>.xml``, read once."""
    root = ET.parse(aircraft_file(name)).getroot()
    CD0, K = drag_polar(root)
    return AirframeNumbers(
        mass_kg=_unit_value(root.find("mass_balance/emptywt"), _MASS, "mass_balance/emptywt"),
        wing_area_m2=_unit_value(root.find("metrics/wingarea"), _AREA, "metrics/wingarea"),
        span_m=_unit_value(root.find("metrics/wingspan"), _LENGTH, "metrics/wingspan"),
        CD0=CD0, K=K)


def aircraft(name: str = ALBATROSS) -> Aircraft:
    """The aircraft ``name``: its XML's numbers and its vehicle; ValueError naming the known ones."""
    if name not in VEHICLES:
        raise ValueError(f"unknown aircraft {name!r}; known: {list(NAMES)}")
    return Aircraft(name, airframe_numbers(name), VEHICLES[name])
