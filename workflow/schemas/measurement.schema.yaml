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
  response:
    type: object
    description: "Case 2's response to the footing and the structure under it (src/granular/physics/response.py, structure.py; docs/science.md, \"The response to the footing\"). Every height list is added to the control height h_O (point O's height, else the first point's); Case 1 measures only the slabs' total force."
    properties:
      slab_heights: {type: array, items: {type: number}, default: [0.15, 0.25, 0.40], description: "centres of the horizontal slabs of the load by depth, beside h_O [m]"}
      slab_thickness_D: {type: number, exclusiveMinimum: 0, default: 5.0, description: "slab thickness t, in mean diameters D"}
      band_heights: {type: array, items: {type: number}, default: [0.25, 0.40], description: "centres of the profile bands, beside h_O [m]"}
      band_half_height_D: {type: number, exclusiveMinimum: 0, default: 1.0, description: "a profile band is h_b ± this, in D"}
      bin_width_D: {type: number, exclusiveMinimum: 0, default: 1.0, description: "width of the |x| bins of the profile, in D"}
      region_half_width: {type: number, exclusiveMinimum: 0, default: 0.12, description: "the structure region under the footing is |x| < this [m]"}
      region_min_h: {type: number, minimum: 0, default: 0.30, description: "… and h > this (up to the free surface) [m]"}
    additionalProperties: false
    default: {}
required: [control_volume, points]
additionalProperties: false
