// Runs the Khronos glTF validator (npm package gltf-validator) on one .gltf/.glb file and prints
// "errors=<n> warnings=<n>" on the first line, then up to 20 error messages, one per line.
// External buffers and images are loaded from the file's folder. Exit code 0 when the validator
// ran (whatever it found), 2 when it could not run.
//
// Usage: node gltf_validate.js FILE   (finds the package under $P25_NODE_TOOLS/node_modules,
// default /opt/p25-tools)
'use strict';
const fs = require('fs');
const path = require('path');

const toolsDir = process.env.P25_NODE_TOOLS || '/opt/p25-tools';
let validator;
try {
  validator = require(path.join(toolsDir, 'node_modules', 'gltf-validator'));
} catch (e) {
  console.error('gltf-validator not found under ' + toolsDir + ': ' + e.message);
  process.exit(2);
}
if (process.argv.length < 3) {
  console.error('usage: node gltf_validate.js FILE');
  process.exit(2);
}
const file = process.argv[2];
const dir = path.dirname(path.resolve(file));
const bytes = fs.readFileSync(file);
validator
    .validateBytes(new Uint8Array(bytes), {
      uri: path.basename(file),
      maxIssues: 0,
      externalResourceFunction: (uri) => new Promise((resolve, reject) => {
        const full = path.resolve(dir, decodeURIComponent(uri));
        fs.readFile(full, (err, data) => err ? reject(err.toString()) : resolve(data));
      }),
    })
    .then((result) => {
      const issues = result.issues;
      console.log('errors=' + issues.numErrors + ' warnings=' + issues.numWarnings);
      let shown = 0;
      for (const m of issues.messages) {
        if (m.severity === 0 && shown < 20) {
          console.log(m.code + ' ' + (m.pointer || '') + ' ' + m.message);
          ++shown;
        }
      }
    })
    .catch((err) => {
      console.error('validator failed: ' + err);
      process.exit(2);
    });
