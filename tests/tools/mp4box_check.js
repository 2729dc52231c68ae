// Parses one MP4 with mp4box.js (GPAC's JavaScript port, npm package mp4box) and prints
//   tracks=<n>
//   track id=<id> codec=<codec> handler=<hdlr> oti=0x<oti> streamType=<st> dsi=<hex> samples=<n>
// one line per track. Exit code 0 when the file parsed without any error or warning, 1 when
// mp4box.js reported one (printed as "error: ..."), 2 when the tool could not run.
//
// Usage: node mp4box_check.js FILE   (finds the package under $P25_NODE_TOOLS/node_modules,
// default /opt/p25-tools; the package's "main" is broken for CommonJS, so dist/mp4box.all.cjs)
'use strict';
const fs = require('fs');
const path = require('path');

const toolsDir = process.env.P25_NODE_TOOLS || '/opt/p25-tools';
let MP4Box;
try {
  MP4Box = require(path.join(toolsDir, 'node_modules', 'mp4box', 'dist', 'mp4box.all.cjs'));
} catch (e) {
  console.error('mp4box not found under ' + toolsDir + ': ' + e.message);
  process.exit(2);
}
if (process.argv.length < 3) {
  console.error('usage: node mp4box_check.js FILE');
  process.exit(2);
}
const errors = [];
for (const level of ['error', 'warn']) {
  const orig = console[level];
  console[level] = (...args) => {
    errors.push(args.join(' '));
    orig.apply(console, args);
  };
}
const bytes = fs.readFileSync(process.argv[2]);
const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
ab.fileStart = 0;
const file = MP4Box.createFile();
let info = null;
file.onError = (module, msg) => errors.push(module + ': ' + msg);
file.onReady = (i) => { info = i; };
try {
  file.appendBuffer(ab);
  file.flush();
} catch (e) {
  errors.push('exception: ' + e.message);
}
const hex = (a) => Array.from(a || []).map((b) => b.toString(16).padStart(2, '0')).join('');
if (info) {
  console.log('tracks=' + info.tracks.length);
  for (const t of info.tracks) {
    const trak = file.getTrackById(t.id);
    let line = 'track id=' + t.id + ' codec=' + t.codec;
    try {
      line += ' handler=' + trak.mdia.hdlr.handler;
      const entry = trak.mdia.minf.stbl.stsd.entries[0];
      if (entry.esds && entry.esds.esd) {
        const dcd = entry.esds.esd.findDescriptor(4);
        if (dcd) {
          line += ' oti=0x' + dcd.oti.toString(16).padStart(2, '0') + ' streamType=' +
              dcd.streamType;
          const dsi = dcd.findDescriptor(5);
          line += ' dsi=' + (dsi ? hex(dsi.data) : '');
        }
      }
    } catch (e) {
      errors.push('inspecting track ' + t.id + ': ' + e.message);
    }
    line += ' samples=' + t.nb_samples;
    console.log(line);
  }
} else {
  errors.push('onReady was never called');
}
for (const e of errors) console.log('error: ' + e);
process.exit(errors.length ? 1 : 0);
