// Errors from the solver: a readable message and a stable code.

/** Stable error codes; see the README for what each means. */
export type RegradeErrorCode =
  | 'bad_gltf'
  | 'unsupported_gltf'
  | 'no_body'
  | 'no_garment'
  | 'topology_mismatch'
  | 'skeleton_mismatch'
  | 'no_bones'
  | 'non_manifold'
  | 'bad_input'
  | 'bad_option'
  | 'too_large'
  | 'scale_mismatch'
  | 'open_body'
  | 'garment_inside_body'
  | 'garment_far_from_body'
  | 'time_limit'
  | 'solver'
  | 'patterns'
  | 'write'
  | 'panic'
  | 'cancelled'
  | 'worker_crashed'
  | 'internal';

export class RegradeError extends Error {
  readonly code: RegradeErrorCode;

  constructor(code: RegradeErrorCode, message: string) {
    super(message);
    this.name = 'RegradeError';
    this.code = code;
  }
}

/**
 * Turns anything the wasm core threw into a RegradeError. Coded errors keep their code;
 * a wasm trap (a Rust panic aborts the instance, seen as `RuntimeError: unreachable`)
 * becomes `panic` with the panic's own message when the hook recorded one.
 */
export function toRegradeError(error: unknown, panicMessage?: () => string): RegradeError {
  if (error instanceof RegradeError) return error;
  const code = error instanceof Error && 'code' in error ? error.code : undefined;
  if (error instanceof Error && typeof code === 'string') {
    return new RegradeError(code as RegradeErrorCode, error.message);
  }
  if (error instanceof WebAssembly.RuntimeError) {
    const detail = panicMessage?.() || error.message;
    return new RegradeError('panic', `regrade: the solver crashed (${detail}); it will restart for the next job`);
  }
  return new RegradeError('internal', `regrade: ${error instanceof Error ? error.message : String(error)}`);
}
