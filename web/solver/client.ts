// The page's side of the solver: one worker, one job at a time, queued. Cancelling a job
// (AbortSignal) terminates the worker; the next job starts a fresh one. A crashed worker
// (or one whose wasm instance panicked) is replaced the same way. An idle worker can be
// dropped after `idleTimeoutMs`.

import { RegradeError } from './errors.js';
import {
  transferables,
  type BoneMatch,
  type Inspection,
  type JobOptions,
  type SolverRequest,
  type SolverResponse,
  type TransferOutput,
  type TransferProgress,
  type TransferMeshesRequestBody,
  type TransferRequestBody,
} from './protocol.js';

type Job = {
  request: SolverRequest;
  resolve: (response: SolverResponse) => void;
  reject: (error: RegradeError) => void;
  onProgress?: (progress: TransferProgress) => void;
  signal?: AbortSignal;
};

export interface SolverClientOptions {
  /** Terminate the worker after this long without a job (ms); 0 keeps it. */
  idleTimeoutMs?: number;
}

export class SolverClient {
  private worker: Worker | null = null;
  private queue: Job[] = [];
  private running: Job | null = null;
  private nextId = 1;
  private idleTimer: ReturnType<typeof setTimeout> | null = null;

  constructor(
    private readonly createWorker: () => Worker,
    private readonly options: SolverClientOptions = {},
  ) {}

  inspect(bytes: ArrayBuffer, signal?: AbortSignal): Promise<Inspection> {
    return this.submit({ type: 'inspect', id: this.nextId++, bytes }, signal).then((response) => {
      if (response.type !== 'inspected') throw new RegradeError('internal', 'regrade: unexpected worker response');
      return response.result;
    });
  }

  /** How a transfer with `options` would match the bones of `source` and `target` (GLB bytes, transferred). */
  matchBones(source: ArrayBuffer, target: ArrayBuffer, options: JobOptions = {}, signal?: AbortSignal): Promise<BoneMatch> {
    return this.submit({ type: 'matchBones', id: this.nextId++, source, target, options }, signal).then((response) => {
      if (response.type !== 'bonesMatched') throw new RegradeError('internal', 'regrade: unexpected worker response');
      return response.result;
    });
  }

  transfer(body: TransferRequestBody, { signal, onProgress }: { signal?: AbortSignal; onProgress?: (p: TransferProgress) => void } = {}): Promise<TransferOutput> {
    return this.submit({ type: 'transfer', id: this.nextId++, ...body }, signal, onProgress).then((response) => {
      if (response.type !== 'transferred') throw new RegradeError('internal', 'regrade: unexpected worker response');
      return response.result;
    });
  }

  transferMeshes(
    body: TransferMeshesRequestBody,
    { signal, onProgress }: { signal?: AbortSignal; onProgress?: (p: TransferProgress) => void } = {},
  ): Promise<TransferOutput> {
    return this.submit({ type: 'transferMeshes', id: this.nextId++, ...body }, signal, onProgress).then((response) => {
      if (response.type !== 'transferred') throw new RegradeError('internal', 'regrade: unexpected worker response');
      return response.result;
    });
  }

  /**
   * Runs the core's warm-up (`warmUp` in worker.ts: jobs of about half a second each), so the
   * first transfer does not wait for the engine to compile the hot code. The parts are queued
   * one after the other, so a transfer submitted meanwhile waits only for the running part, and
   * after it the worker runs none. Resolves to the number of parts the worker ran.
   */
  async warmUp(signal?: AbortSignal): Promise<number> {
    for (let part = 0; ; part++) {
      const response = await this.submit({ type: 'warmUp', id: this.nextId++, part }, signal);
      if (response.type !== 'warmedUp') throw new RegradeError('internal', 'regrade: unexpected worker response');
      if (!response.ran) return part;
    }
  }

  /** Terminates the worker and rejects every pending job. */
  dispose(): void {
    this.stopWorker();
    for (const job of this.queue.splice(0)) job.reject(new RegradeError('cancelled', 'regrade: solver disposed'));
    this.running?.reject(new RegradeError('cancelled', 'regrade: solver disposed'));
    this.running = null;
  }

  private submit(request: SolverRequest, signal?: AbortSignal, onProgress?: (p: TransferProgress) => void): Promise<SolverResponse> {
    return new Promise((resolve, reject) => {
      if (signal?.aborted) return reject(new RegradeError('cancelled', 'regrade: job cancelled'));
      const job: Job = { request, resolve, reject, signal, onProgress };
      signal?.addEventListener('abort', () => this.cancel(job), { once: true });
      this.queue.push(job);
      this.pump();
    });
  }

  private cancel(job: Job): void {
    const queued = this.queue.indexOf(job);
    if (queued >= 0) this.queue.splice(queued, 1);
    else if (this.running !== job) return; // already finished
    if (this.running === job) {
      this.stopWorker();
      this.running = null;
    }
    job.reject(new RegradeError('cancelled', 'regrade: job cancelled'));
    this.pump();
  }

  private pump(): void {
    if (this.running) return;
    const job = this.queue.shift();
    if (!job) return this.armIdleTimer();
    if (this.idleTimer) clearTimeout(this.idleTimer);
    this.running = job;
    const worker = this.ensureWorker();
    worker.postMessage(job.request, transferables(job.request));
  }

  private armIdleTimer(): void {
    const timeout = this.options.idleTimeoutMs ?? 0;
    if (!timeout || !this.worker) return;
    if (this.idleTimer) clearTimeout(this.idleTimer);
    this.idleTimer = setTimeout(() => {
      if (!this.running && this.queue.length === 0) this.stopWorker();
    }, timeout);
  }

  private ensureWorker(): Worker {
    if (this.worker) return this.worker;
    const worker = this.createWorker();
    worker.onmessage = (event: MessageEvent<SolverResponse>) => {
      const job = this.running;
      const message = event.data;
      if (!job || job.request.id !== message.id) return;
      if (message.type === 'progress') {
        job.onProgress?.(message.progress);
        return;
      }
      this.running = null;
      // After a panic the wasm instance is unusable: the next job gets a fresh worker.
      if (message.type === 'error' && message.code === 'panic') this.stopWorker();
      if (message.type === 'error') job.reject(new RegradeError(message.code, message.message));
      else job.resolve(message);
      this.pump();
    };
    worker.onerror = (event) => {
      event.preventDefault();
      const job = this.running;
      this.stopWorker();
      this.running = null;
      job?.reject(new RegradeError('worker_crashed', `regrade: the solver worker crashed (${event.message || 'it stopped, or its script could not load'})`));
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
