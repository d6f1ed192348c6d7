// A small plot of the total energy per iteration (log scale), one colour per layer.

const colors = ['#2f5fa8', '#b5473f', '#4f9a6a', '#9a7a3f', '#7a4f9a'];

export class EnergyPlot {
  private series: number[][] = [];
  private frame = 0;

  constructor(private readonly canvas: HTMLCanvasElement) {
    new ResizeObserver(() => this.draw()).observe(canvas);
    this.clear();
  }

  clear(): void {
    this.series = [];
    this.draw();
  }

  add(layer: number, energy: number): void {
    if (!(energy > 0) || !Number.isFinite(energy)) return;
    (this.series[layer] ??= []).push(energy);
    if (!this.frame) this.frame = requestAnimationFrame(() => ((this.frame = 0), this.draw()));
  }

  private draw(): void {
    const context = this.canvas.getContext('2d');
    if (!context) return;
    // Drawn at twice its displayed size, whatever that is, so text stays sharp and unstretched.
    const k = 2;
    const [cssWidth, cssHeight] = [this.canvas.clientWidth, this.canvas.clientHeight];
    if (cssWidth > 0 && cssHeight > 0 && (this.canvas.width !== cssWidth * k || this.canvas.height !== cssHeight * k)) {
      [this.canvas.width, this.canvas.height] = [cssWidth * k, cssHeight * k];
    }
    const { width, height } = this.canvas;
    context.clearRect(0, 0, width, height);
    context.font = `${11 * k}px sans-serif`;
    context.fillStyle = '#666';
    const values = this.series.flat();
    if (values.length === 0) {
      context.fillText('energy per iteration', 6 * k, 14 * k);
      return;
    }
    const logs = values.map(Math.log10);
    const [lo, hi] = [Math.min(...logs), Math.max(...logs)];
    const span = Math.max(hi - lo, 1e-6);
    const count = Math.max(...this.series.map((s) => s?.length ?? 0), 2);
    this.series.forEach((s, layer) => {
      if (!s) return;
      context.strokeStyle = colors[layer % colors.length];
      context.lineWidth = 1.5 * k;
      context.beginPath();
      s.forEach((e, i) => {
        const x = 4 * k + ((width - 8 * k) * i) / (count - 1);
        const y = height - 4 * k - ((height - 20 * k) * (Math.log10(e) - lo)) / span;
        if (i === 0) context.moveTo(x, y);
        else context.lineTo(x, y);
      });
      context.stroke();
    });
    context.fillText(`energy (log) · ${values.length} iterations and collision steps`, 6 * k, 13 * k);
  }
}
