// The solver as a node worker thread (worker_threads), for `transferMany`'s pool in node:
// the same requests and responses as the browser's Web Worker (web/solver/worker.ts), the
// wasm module loaded from beside the generated bindings before the first request.

import { readFile } from 'node:fs/promises';
import { parentPort } from 'node:worker_threads';
import { loadRaw } from './raw.js';
import { handle } from './worker.js';
import { transferables, type SolverRequest } from './protocol.js';

const port = parentPort;
if (port) {
  const ready = readFile(new URL('../generated/regrade_wasm_bg.wasm', import.meta.url)).then((bytes) => loadRaw(bytes));
  port.on('message', (request: SolverRequest) => {
    void ready.then(() => handle(request, (response) => port.postMessage(response, transferables(response) as never)));
  });
}
