// The page's side of the solver: one worker, one job at a time, queued. Cancelling a job
// (AbortSignal) terminates the worker; the next job starts a fresh one. A crashed worker
// is replaced the same way.

import { RegradeError } from './errors';
import type { Inspection, SolverRequest, SolverResponse } from './protocol';

type Job = {
  request: SolverRequest;
  resolve: (response: SolverResponse) => void;
  reject: (error: RegradeError) => void;
  signal?: AbortSignal;
};

export class SolverClient {
  private worker: Worker | null = null;
  private queue: Job[] = [];
  private running: Job | null = null;
  private nextId = 1;

  constructor(private readonly createWorker: () => Worker) {}

  inspect(bytes: ArrayBuffer, signal?: AbortSignal): Promise<Inspection> {
    return this.submit({ type: 'inspect', id: this.nextId++, bytes }, signal).then((response) => {
      if (response.type !== 'inspected') throw new RegradeError('internal', 'regrade: unexpected worker response');
      return response.result;
    });
  }

  /** Terminates the worker and rejects every pending job. */
  dispose(): void {
    this.stopWorker();
    for (const job of this.queue.splice(0)) job.reject(new RegradeError('cancelled', 'regrade: solver disposed'));
    this.running?.reject(new RegradeError('cancelled', 'regrade: solver disposed'));
    this.running = null;
  }

  private submit(request: SolverRequest, signal?: AbortSignal): Promise<SolverResponse> {
    return new Promise((resolve, reject) => {
      if (signal?.aborted) return reject(new RegradeError('cancelled', 'regrade: job cancelled'));
      const job: Job = { request, resolve, reject, signal };
      signal?.addEventListener('abort', () => this.cancel(job), { once: true });
      this.queue.push(job);
      this.pump();
    });
  }

  private cancel(job: Job): void {
    const queued = this.queue.indexOf(job);
    if (queued >= 0) this.queue.splice(queued, 1);
    if (this.running === job) {
      this.stopWorker();
      this.running = null;
    }
    job.reject(new RegradeError('cancelled', 'regrade: job cancelled'));
    this.pump();
  }

  private pump(): void {
    if (this.running || this.queue.length === 0) return;
    const job = this.queue.shift()!;
    this.running = job;
    const worker = this.ensureWorker();
    worker.postMessage(job.request, 'bytes' in job.request ? [job.request.bytes] : []);
  }

  private ensureWorker(): Worker {
    if (this.worker) return this.worker;
    const worker = this.createWorker();
    worker.onmessage = (event: MessageEvent<SolverResponse>) => {
      const job = this.running;
      if (!job || job.request.id !== event.data.id) return;
      this.running = null;
      // After a panic the wasm instance is unusable: the next job gets a fresh worker.
      if (event.data.type === 'error' && event.data.code === 'panic') this.stopWorker();
      if (event.data.type === 'error') job.reject(new RegradeError(event.data.code, event.data.message));
      else job.resolve(event.data);
      this.pump();
    };
    worker.onerror = (event) => {
      event.preventDefault();
      const job = this.running;
      this.stopWorker();
      this.running = null;
      job?.reject(new RegradeError('worker_crashed', `regrade: the solver worker crashed (${event.message})`));
      this.pump();
    };
    this.worker = worker;
    return worker;
  }

  private stopWorker(): void {
    this.worker?.terminate();
    this.worker = null;
  }
}
