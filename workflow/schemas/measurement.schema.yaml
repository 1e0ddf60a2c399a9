$schema: "https://json-schema.org/draft/2020-12/schema"
description: What the extraction measures in each packing (src/granular/physics/extraction.py).
type: object
properties:
  control_volume: {type: number, exclusiveMinimum: 0, description: "V^c [m²]: Σ^c = σ^m V^c"}
  points:
    type: object
    description: "control points, name → [x, h] in m (x from the box centre, h above the floor)"
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9]*$"}
    additionalProperties:
      type: array
      items: {type: number}
      minItems: 2
      maxItems: 2
  mirror: {type: boolean, default: false, description: "also sample each point's mirror (−x, h); σ_xz flips sign there"}
  profile:
    type: object
    description: Horizontal bands for the σ(h) profile and the gravity regression.
    properties:
      bin_height: {type: number, exclusiveMinimum: 0, default: 0.02, description: "band height [m]"}
      wall_clearance: {type: number, minimum: 0, default: 0.05, description: "grains closer than this to a side wall are left out [m]"}
      floor_clearance: {type: number, minimum: 0, default: 0.03, description: "bands below this height are left out of the fit [m]"}
      surface_clearance: {type: number, minimum: 0, default: 0.05, description: "bands within this of the free surface are left out of the fit [m]"}
    additionalProperties: false
    default: {}
  packing_sample:
    type: object
    description: "Packing sample: every grain whose centre lies at h_point ± band_half_height, away from the walls"
    properties:
      point: {type: string, description: "name of the control point whose height sets the band"}
      band_half_height: {type: number, exclusiveMinimum: 0, description: "Δh [m]"}
      wall_clearance: {type: number, minimum: 0, description: "distance kept from the side walls [m]"}
    required: [point, band_half_height, wall_clearance]
    additionalProperties: false
required: [control_volume, points]
additionalProperties: false
