// What the pages expose on `window` for the browser tests (web/main.ts, the solver client
// example) and what the tests put there themselves.
export {};

declare global {
  interface Window {
    /** web/main.ts: the fingerprint of a garment shown on a stage. */
    regrade: { garmentChecksum(name: string, stage?: string): number | null };
    /** web/examples/solver-client.ts. */
    solverClient: {
      idleTimeoutMs: number;
      inspect(): Promise<{ meshes: number } | { code: string }>;
      crashNextWorker(): void;
      warmUp(withTransfer: boolean): Promise<{ parts: number; transferred?: boolean }>;
      workers(): { started: number; stopped: number };
    };
    /** tests/browser/demo.test.ts: the progress line's texts with the garment's checksum. */
    progressLog: { text: string; checksum: number | null }[];
  }
}
