// The parameters panel: the method's tunables with the core's defaults (crates/core
// `TransferOptions::default`), each explained in a tooltip, read into the job options
// (keys of `JobOptions::from_json` in crates/job/src/options.rs).

interface NumberParameter {
  kind: 'number';
  key: 'alpha_loose' | 'alpha_strong' | 'beta' | 'collision_batch';
  label: string;
  defaultValue: number;
  min: number;
  step: number;
  integer?: boolean;
  tip: string;
}
interface ChoiceParameter {
  kind: 'choice';
  key: 'solver';
  label: string;
  choices: [string, string][];
  defaultValue: string;
  tip: string;
}
interface ThresholdParameter {
  kind: 'threshold';
  key: 'tight_threshold_cm';
  label: string;
  defaultCm: number;
  tip: string;
}
/** A choice that sets several job options at once (an empty set: the core's defaults). */
interface PresetParameter {
  kind: 'preset';
  key: 'collision_steps';
  label: string;
  choices: [string, string, JobParameterValues][];
  defaultValue: string;
  tip: string;
}
type Parameter = NumberParameter | ChoiceParameter | ThresholdParameter | PresetParameter;

const parameters: Parameter[] = [
  {
    kind: 'threshold',
    key: 'tight_threshold_cm',
    label: 'Tight-region threshold',
    defaultCm: 1.5,
    tip:
      'Garment triangles closer than this to the source body form the tight regions (§5.2): they keep their distance to the skin on the target. ' +
      'Auto picks twice the 5th percentile of the garment–body distances plus 0.5 cm (at most 3 cm).',
  },
  {
    kind: 'number',
    key: 'alpha_loose',
    label: 'Relative location α, loose',
    defaultValue: 0.5,
    min: 0,
    step: 0.1,
    tip:
      'Weight of the relative-location term (Eq. 2) on loose regions: how strongly each vertex keeps its place along and around its bone after the proportional scaling (its distance to the bone stays free). ' +
      'Lower lets the shape term keep the design’s surface more; higher follows the proportional scaling more.',
  },
  {
    kind: 'number',
    key: 'alpha_strong',
    label: 'Relative location α, strong',
    defaultValue: 1000,
    min: 0,
    step: 10,
    tip: 'Weight of the relative-location term on boundaries, seams and tight regions: hems and seams stay at the same place on the body, as the paper keeps them.',
  },
  {
    kind: 'number',
    key: 'beta',
    label: 'Fit weight β',
    defaultValue: 1000,
    min: 0,
    step: 10,
    tip: 'Weight of the fit term (Eq. 3): how strongly tight regions keep their source distance to the skin.',
  },
  {
    kind: 'choice',
    key: 'solver',
    label: 'Linear solver',
    choices: [
      ['cholesky', 'Cholesky (direct)'],
      ['cg', 'Conjugate gradient'],
    ],
    defaultValue: 'cholesky',
    tip: 'How each iteration’s sparse linear system is solved: a Cholesky factorisation reused across iterations, or preconditioned conjugate gradients (less memory, iterative).',
  },
  {
    kind: 'number',
    key: 'collision_batch',
    label: 'Collision batch',
    defaultValue: 2,
    min: 1,
    step: 1,
    integer: true,
    tip: 'Colliding vertices constrained per collision step (§5.3; 2 in the paper). Larger batches take fewer re-solves; a stalled front escalates it automatically.',
  },
  {
    kind: 'preset',
    key: 'collision_steps',
    label: 'Collision steps',
    choices: [
      ['paper', 'Two at a time (the paper)', {}],
      ['fast', 'Band by band (faster)', { collision_batch_band_cm: 0.5, collision_step_iterations: 1 }],
    ],
    defaultValue: 'paper',
    tip:
      'How the collisions are resolved, top to bottom (§5.3). The paper: the batch above per step, each step optimised to convergence. ' +
      'Band by band: every colliding vertex within 0.5 cm below the highest per step, one iteration per step; 1.2–5× faster, ' +
      'about the same mean normal deviation over the shipped garments (4.45° against 4.43°; up to 0.15° more on some).',
  },
];

export type JobParameterValues = Record<string, number | string>;

function row(id: string, label: string, tip: string, control: HTMLElement, extra?: HTMLElement): HTMLElement {
  const wrapper = document.createElement('div');
  wrapper.className = 'param';
  const labelElement = document.createElement('label');
  labelElement.htmlFor = id;
  labelElement.textContent = label;
  const tipElement = document.createElement('span');
  tipElement.className = 'tip';
  tipElement.id = `${id}-tip`;
  tipElement.setAttribute('role', 'tooltip');
  tipElement.textContent = tip;
  control.id = id;
  control.setAttribute('aria-describedby', tipElement.id);
  control.dataset.testid = id;
  const controls = document.createElement('div');
  controls.className = 'param-controls';
  controls.append(control, ...(extra ? [extra] : []));
  wrapper.append(labelElement, controls, tipElement);
  return wrapper;
}

/** The panel's form: builds its rows into `container` and reads them into job options. */
export class ParametersPanel {
  private readonly inputs = new Map<string, HTMLInputElement | HTMLSelectElement>();
  private thresholdCm!: HTMLInputElement;

  constructor(container: HTMLElement, reset: HTMLButtonElement) {
    for (const p of parameters) {
      const id = `param-${p.key.replaceAll('_', '-')}`;
      if (p.kind === 'number') {
        const input = document.createElement('input');
        input.type = 'number';
        input.min = String(p.min);
        input.step = String(p.step);
        input.inputMode = p.integer ? 'numeric' : 'decimal';
        this.inputs.set(p.key, input);
        container.appendChild(row(id, p.label, p.tip, input));
      } else if (p.kind === 'choice' || p.kind === 'preset') {
        const select = document.createElement('select');
        for (const [value, text] of p.choices) select.add(new Option(text, value));
        this.inputs.set(p.key, select);
        container.appendChild(row(id, p.label, p.tip, select));
      } else {
        const mode = document.createElement('select');
        mode.add(new Option('auto', 'auto'));
        mode.add(new Option('fixed', 'fixed'));
        this.thresholdCm = document.createElement('input');
        this.thresholdCm.type = 'number';
        this.thresholdCm.min = '0';
        this.thresholdCm.step = '0.1';
        this.thresholdCm.inputMode = 'decimal';
        this.thresholdCm.id = `${id}-value`;
        this.thresholdCm.dataset.testid = `${id}-value`;
        this.thresholdCm.setAttribute('aria-label', 'Tight-region threshold in cm');
        const unit = document.createElement('span');
        unit.className = 'unit';
        unit.textContent = 'cm';
        const fixed = document.createElement('span');
        fixed.className = 'fixed-value';
        fixed.append(this.thresholdCm, unit);
        mode.addEventListener('change', () => (this.thresholdCm.disabled = mode.value === 'auto'));
        this.inputs.set(p.key, mode);
        container.appendChild(row(id, p.label, p.tip, mode, fixed));
      }
    }
    reset.addEventListener('click', () => this.reset());
    this.reset();
  }

  reset(): void {
    for (const p of parameters) {
      const input = this.inputs.get(p.key)!;
      if (p.kind === 'threshold') {
        input.value = 'auto';
        this.thresholdCm.value = String(p.defaultCm);
        this.thresholdCm.disabled = true;
      } else input.value = String(p.defaultValue);
    }
  }

  /** The job options for the current values; throws an Error naming a bad field. */
  values(): JobParameterValues {
    const out: JobParameterValues = {};
    for (const p of parameters) {
      const input = this.inputs.get(p.key)!;
      if (p.kind === 'choice') out[p.key] = input.value;
      else if (p.kind === 'preset') Object.assign(out, p.choices.find(([value]) => value === input.value)?.[2] ?? {});
      else if (p.kind === 'threshold') {
        if (input.value === 'auto') out[p.key] = 'auto';
        else out[p.key] = this.number(this.thresholdCm.value, p.label, 0, false);
      } else out[p.key] = this.number(input.value, p.label, p.min, !!p.integer);
    }
    return out;
  }

  private number(text: string, label: string, min: number, integer: boolean): number {
    const value = Number(text);
    if (text.trim() === '' || !Number.isFinite(value) || value < min || (integer && !Number.isInteger(value))) {
      throw new Error(`${label}: enter ${integer ? 'a whole number' : 'a number'} of at least ${min}.`);
    }
    return value;
  }
}
