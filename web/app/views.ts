// The result views, as colours per triangle corner for `Viewer.paint`:
// - the normal deviation heat map: per triangle, the angle between its normal on the
//   source garment and on the result, as the job measured it (`deviationDeg` of its
//   garments), the quantity the paper's design preservation is measured by (§6); 0° is
//   cool, ≥ `heatMaxDegrees` hot;
// - the tight regions F (§5.2) and the vertices where collisions were handled (§5.3), as
//   listed by the job's `vertex_flags` option.

/** The top of the heat map's colour scale, degrees. */
export const heatMaxDegrees = 30;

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
