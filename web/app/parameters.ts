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
type Parameter = NumberParameter | ChoiceParameter | ThresholdParameter;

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
    label: 'Shape weight α, loose',
    defaultValue: 0.5,
    min: 0,
    step: 0.1,
    tip: 'Weight of the shape term (Eq. 2) on loose regions: higher keeps the design’s shape more rigidly, lower follows the body’s proportions more.',
  },
  {
    kind: 'number',
    key: 'alpha_strong',
    label: 'Shape weight α, strong',
    defaultValue: 1000,
    min: 0,
    step: 10,
    tip: 'Weight of the shape term on boundaries, seams and tight regions, where the paper keeps the design strictly.',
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
      } else if (p.kind === 'choice') {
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
