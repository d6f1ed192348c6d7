// The parameters panel: the job options the app shows, built from the option schema
// (`OPTIONS`, generated from crates/core and crates/job): each field's label, tooltip,
// default and range come from there; this file only lists which keys the panel shows.

import { OPTIONS, type JobOptions, type OptionInfo, type OptionKey } from '../lib/options.generated';

/** The options the panel shows, in order. */
const shownKeys: OptionKey[] = ['tight_threshold_cm', 'alpha_loose', 'alpha_strong', 'beta', 'solver', 'collision_batch'];

/** A choice that sets several job options at once (an empty set: the schema's defaults). */
const collisionSteps = {
  key: 'collision_steps',
  label: 'Procedure',
  choices: [
    ['default', 'Contacts (default)', {}],
    ['paper', 'The paper (pinned, two at a time)', { preset: 'paper' }],
  ] as [string, string, JobOptions][],
  tip:
    'Default: collisions as contact planes the fabric slides along, band by band inside the iterations, and loose fabric that does not copy the bulges of the skin under it. ' +
    'The paper: its procedure (§4.2 targets as they are; collisions pinned two at a time, each step optimised to convergence); slower, and the design is less well kept (see BENCHMARKS.md).',
};

/** The fixed threshold offered when a field that also takes a word (`auto`) is switched to a number. */
const fixedStartValue = (info: OptionInfo) => (info.key === 'tight_threshold_cm' ? 1.5 : 0);

const schemaOf = (key: OptionKey): OptionInfo => {
  const info = OPTIONS.find((o) => o.key === key);
  if (!info) throw new Error(`parameters: no option '${key}' in the schema`);
  return info;
};

const tipOf = (info: OptionInfo) => (info.unit ? `${info.doc} (${info.unit})` : info.doc);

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
  /** The number beside a field that also takes a word (`auto`). */
  private readonly fixedValues = new Map<string, HTMLInputElement>();

  constructor(container: HTMLElement, reset: HTMLButtonElement) {
    for (const info of shownKeys.map(schemaOf)) container.appendChild(this.field(info));
    const id = 'param-collision-steps';
    const select = document.createElement('select');
    for (const [value, text] of collisionSteps.choices) select.add(new Option(text, value));
    this.inputs.set(collisionSteps.key, select);
    container.appendChild(row(id, collisionSteps.label, collisionSteps.tip, select));
    reset.addEventListener('click', () => this.reset());
    this.reset();
  }

  private field(info: OptionInfo): HTMLElement {
    const id = `param-${info.key.replaceAll('_', '-')}`;
    const kind = info.kind;
    if (kind.type === 'choice' || kind.type === 'bool') {
      const select = document.createElement('select');
      for (const value of kind.type === 'choice' ? kind.choices : ['true', 'false']) select.add(new Option(value, value));
      this.inputs.set(info.key, select);
      return row(id, info.label, tipOf(info), select);
    }
    if (kind.type !== 'number') throw new Error(`parameters: '${info.key}' cannot be a form field`);
    const number = document.createElement('input');
    number.type = 'number';
    if (Number.isFinite(kind.min)) number.min = String(kind.min);
    if (Number.isFinite(kind.max)) number.max = String(kind.max);
    number.step = kind.integer ? '1' : 'any';
    number.inputMode = kind.integer ? 'numeric' : 'decimal';
    if (!kind.word) {
      this.inputs.set(info.key, number);
      return row(id, info.label, tipOf(info), number);
    }
    // A word or a number: a select (the word, or "fixed") and the number beside it.
    const mode = document.createElement('select');
    mode.add(new Option(kind.word, kind.word));
    mode.add(new Option('fixed', 'fixed'));
    number.id = `${id}-value`;
    number.dataset.testid = `${id}-value`;
    number.setAttribute('aria-label', `${info.label}${info.unit ? ` in ${info.unit}` : ''}`);
    const unit = document.createElement('span');
    unit.className = 'unit';
    unit.textContent = info.unit;
    const fixed = document.createElement('span');
    fixed.className = 'fixed-value';
    fixed.append(number, unit);
    mode.addEventListener('change', () => (number.disabled = mode.value !== 'fixed'));
    this.inputs.set(info.key, mode);
    this.fixedValues.set(info.key, number);
    return row(id, info.label, tipOf(info), mode, fixed);
  }

  reset(): void {
    for (const info of shownKeys.map(schemaOf)) {
      const input = this.inputs.get(info.key)!;
      const fixed = this.fixedValues.get(info.key);
      const value = info.defaultValue;
      if (fixed) {
        const isWord = typeof value === 'string';
        input.value = isWord ? value : 'fixed';
        fixed.value = String(isWord ? fixedStartValue(info) : value);
        fixed.disabled = isWord;
      } else input.value = String(value);
    }
    this.inputs.get(collisionSteps.key)!.value = collisionSteps.choices[0][0];
  }

  /** The job options for the current values; throws an Error naming a bad field. */
  values(): JobOptions {
    const out: Record<string, unknown> = {};
    for (const info of shownKeys.map(schemaOf)) {
      const input = this.inputs.get(info.key)!;
      const fixed = this.fixedValues.get(info.key);
      if (info.kind.type === 'choice') out[info.key] = input.value;
      else if (info.kind.type === 'bool') out[info.key] = input.value === 'true';
      else if (info.kind.type === 'number') {
        if (fixed && input.value !== 'fixed') out[info.key] = input.value;
        else out[info.key] = number((fixed ?? input).value, info);
      }
    }
    Object.assign(out, collisionSteps.choices.find(([value]) => value === this.inputs.get(collisionSteps.key)!.value)?.[2] ?? {});
    return out as JobOptions;
  }
}

/** A field's number, checked against the option's range; throws an Error naming the field. */
function number(text: string, info: OptionInfo): number {
  if (info.kind.type !== 'number') throw new Error(`${info.label}: not a number field`);
  const { min, max, integer } = info.kind;
  const value = Number(text);
  if (text.trim() === '' || !Number.isFinite(value) || value < min || value > max || (integer && !Number.isInteger(value))) {
    const range = Number.isFinite(max) ? `from ${min} to ${max}` : `of at least ${min}`;
    throw new Error(`${info.label}: enter ${integer ? 'a whole number' : 'a number'} ${range}.`);
  }
  return value;
}
