// Real glTF-Transform pipelines over many assets in one Node process, with
// EXT_materials_scratched_anisotropy registered (scratched-anisotropy.mjs). Used by
// tools/tests/test_gltf_transform.py; also a small example of a pipeline that keeps the extension.
//
//   node tools/node/pipeline.mjs IN OUT [STEP ...]     one asset; STEP: prune, prune-keep-attributes,
//                                                     dedup, resize=W,H (the scratch maps only)
// or, many assets in one process:
// stdin:  {"jobs": [{"input": "a.gltf", "output": "out/a.glb", "steps": ["prune", "dedup",
//          {"resize": [64, 64], "slots": "scratchTexture"}]}, ...]}
//         steps run in order; the output's suffix picks .gltf (JSON + .bin + images) or .glb (packed)
// stdout: {"results": [{"output": "...", "ok": true} | {"output": "...", "ok": false, "error": "..."}]}
import { mkdir } from 'node:fs/promises';
import path from 'node:path';
import { Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { dedup, prune, textureCompress } from '@gltf-transform/functions';
import { ScratchedAnisotropyExtension } from './scratched-anisotropy.mjs';

function readStdin() {
  return new Promise((resolve, reject) => {
    const chunks = [];
    process.stdin.on('data', (chunk) => chunks.push(chunk));
    process.stdin.on('end', () => resolve(Buffer.concat(chunks).toString('utf8')));
    process.stdin.on('error', reject);
  });
}

function transform(step) {
  if (step === 'prune') return prune();
  // keepAttributes: prune keeps TANGENT only for slots named *normalTexture*; the extension's
  // scratch map is one (scratchNormalTexture), but a material with the extension and no scratch
  // map still needs TANGENT for its anisotropy axes, which default prune drops.
  if (step === 'prune-keep-attributes') return prune({ keepAttributes: true });
  if (step === 'dedup') return dedup();
  if (step && step.resize) {
    return textureCompress({ resize: step.resize, slots: new RegExp(`^${step.slots || '.*'}$`) });
  }
  throw new Error(`unknown step ${JSON.stringify(step)} (allowed: "prune", "prune-keep-attributes", "dedup", {"resize": [W, H], "slots": NAME})`);
}

// Our extension after the Khronos ones: its write() tidies what KHR_texture_transform wrote.
const io = new NodeIO().setLogger(new Logger(Logger.Verbosity.WARN)).registerExtensions([...ALL_EXTENSIONS, ScratchedAnisotropyExtension]);
function parseStep(word) {
  const match = /^resize=(\d+),(\d+)$/.exec(word);
  return match ? { resize: [Number(match[1]), Number(match[2])], slots: 'scratchNormalTexture' } : word;
}

const argv = process.argv.slice(2);
const request = argv.length >= 2
  ? { jobs: [{ input: argv[0], output: argv[1], steps: argv.slice(2).map(parseStep) }] }
  : JSON.parse(await readStdin());
const results = [];
for (const job of request.jobs) {
  try {
    const document = await io.read(job.input);
    document.setLogger(new Logger(Logger.Verbosity.WARN));   // stdout carries the JSON answer only
    const steps = (job.steps || []).map(transform);
    if (steps.length) await document.transform(...steps);
    await mkdir(path.dirname(job.output), { recursive: true });
    await io.write(job.output, document);
    results.push({ output: job.output, ok: true });
  } catch (error) {
    results.push({ output: job.output, ok: false, error: String(error && error.stack || error) });
  }
}
if (argv.length >= 2) {
  const [result] = results;
  process.stderr.write(result.ok ? `wrote ${result.output}\n` : `${result.error}\n`);
  process.exit(result.ok ? 0 : 1);
}
process.stdout.write(JSON.stringify({ results }) + '\n');
