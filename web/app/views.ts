// The result views, as colours per triangle corner for `Viewer.paint`:
// - the normal deviation heat map: per triangle, the angle between its normal on the
//   source garment and on the result (same topology), the quantity the paper's design
//   preservation is measured by (§6, "normal deviation"); 0° is cool, ≥ `heatMaxDegrees`
//   hot;
// - the tight regions F (§5.2) and the vertices where collisions were handled (§5.3), as
//   listed by the job's `vertex_flags` option.

/** The top of the heat map's colour scale, degrees. */
export const heatMaxDegrees = 30;

/** Per-triangle angle (degrees) between the source and result normals of the same triangle. */
export function normalDeviationDegrees(source: Float32Array, result: Float32Array, indices: Uint32Array): Float32Array {
  const angles = new Float32Array(indices.length / 3);
  const normal = (p: Float32Array, a: number, b: number, c: number) => {
    const [ux, uy, uz] = [p[3 * b] - p[3 * a], p[3 * b + 1] - p[3 * a + 1], p[3 * b + 2] - p[3 * a + 2]];
    const [vx, vy, vz] = [p[3 * c] - p[3 * a], p[3 * c + 1] - p[3 * a + 1], p[3 * c + 2] - p[3 * a + 2]];
    const n = [uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx];
    const length = Math.hypot(n[0], n[1], n[2]);
    return length > 0 ? n.map((x) => x / length) : null;
  };
  for (let t = 0; t < angles.length; t++) {
    const [a, b, c] = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
    const n0 = normal(source, a, b, c);
    const n1 = normal(result, a, b, c);
    if (!n0 || !n1) continue;
    const cos = Math.min(1, Math.max(-1, n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]));
    angles[t] = (Math.acos(cos) * 180) / Math.PI;
  }
  return angles;
}

/** The heat map colour of an angle: blue (0°) → green → yellow → red (≥ heatMaxDegrees), linear RGB. */
export function heatColor(degrees: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, degrees / heatMaxDegrees));
  const stops: [number, number, number][] = [
    [0.05, 0.2, 0.75],
    [0.1, 0.65, 0.35],
    [0.95, 0.8, 0.1],
    [0.85, 0.1, 0.08],
  ];
  const s = x * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(s));
  const f = s - i;
  return [0, 1, 2].map((k) => stops[i][k] + f * (stops[i + 1][k] - stops[i][k])) as [number, number, number];
}

/** The CSS gradient of the heat map's scale, for its legend. */
export function heatGradientCss(): string {
  const steps = [0, 0.25, 0.5, 0.75, 1].map((x) => {
    const [r, g, b] = heatColor(x * heatMaxDegrees).map((c) => Math.round(255 * Math.pow(c, 1 / 2.2)));
    return `rgb(${r} ${g} ${b}) ${x * 100}%`;
  });
  return `linear-gradient(to right, ${steps.join(', ')})`;
}

export const tightColor: [number, number, number] = [0.02, 0.55, 0.5];
export const collisionColor: [number, number, number] = [0.9, 0.05, 0.45];

export interface Paint {
  base: [number, number, number];
  /** Per-triangle angles for the heat map, or null. */
  heat: Float32Array | null;
  tight: Set<number> | null;
  collisions: Set<number> | null;
}

/** Colours per triangle corner: flagged vertices over the heat map over the fabric. */
export function cornerColors(indices: Uint32Array, paint: Paint): Float32Array {
  const colors = new Float32Array(indices.length * 3);
  for (let corner = 0; corner < indices.length; corner++) {
    const v = indices[corner];
    const color = paint.collisions?.has(v)
      ? collisionColor
      : paint.tight?.has(v)
        ? tightColor
        : paint.heat
          ? heatColor(paint.heat[Math.floor(corner / 3)])
          : paint.base;
    colors.set(color, corner * 3);
  }
  return colors;
}
