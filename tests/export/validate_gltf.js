// Validates one .gltf with the Khronos glTF validator (npm `gltf-validator`)
// and prints its report as JSON; exit 1 when the report has errors.
// Usage: node validate_gltf.js FILE.gltf   (NODE_PATH: node_modules holding it)
const fs = require('fs');
const validator = require('gltf-validator');
const file = process.argv[2];
const data = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(data, { uri: file, maxIssues: 100 })
  .then((report) => {
    console.log(JSON.stringify(report, null, 1));
    process.exit(report.issues.numErrors === 0 ? 0 : 1);
  })
  .catch((e) => {
    console.error(e);
    process.exit(2);
  });
