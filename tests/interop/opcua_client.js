// A second OPC UA stack against the soft-PLC: node-opcua's client, SecurityMode None.
//
// usage: node opcua_client.js URL HEARTBEAT_NODE INPUT_NODE INPUT_VALUE OUTPUT_NODE PKI_DIR
//
// Reads the PLC heartbeat twice, 0.5 s apart; writes INPUT_VALUE (a Float) to the input
// node; tries to write 0 (a UInt32) to the output node. Prints one JSON line:
// {"beats": [b1, b2], "input_write": "Good", "output_write": "BadNotWritable"}
// and exits 0; on any failure prints the error and exits 1.
"use strict";

const path = require("path");
const { OPCUACertificateManager } = require("node-opcua-certificate-manager");
const {
  OPCUAClient,
  MessageSecurityMode,
  SecurityPolicy,
  AttributeIds,
  DataType,
} = require("node-opcua-client");

async function main() {
  const [url, heartbeat, input, inputValue, output, pkiDir] = process.argv.slice(2);
  const client = OPCUAClient.create({
    applicationName: "node-opcua interop test",
    securityMode: MessageSecurityMode.None,
    securityPolicy: SecurityPolicy.None,
    endpointMustExist: false,
    connectionStrategy: { maxRetry: 1, initialDelay: 200 },
    clientCertificateManager: new OPCUACertificateManager({
      rootFolder: path.resolve(pkiDir),
      automaticallyAcceptUnknownCertificate: true,
    }),
  });
  await client.connect(url);
  try {
    const session = await client.createSession();
    const readBeat = async () => {
      const dv = await session.read({ nodeId: heartbeat, attributeId: AttributeIds.Value });
      if (!dv.statusCode.isGood()) throw new Error(`heartbeat read: ${dv.statusCode.name}`);
      return Number(dv.value.value);
    };
    const first = await readBeat();
    await new Promise((resolve) => setTimeout(resolve, 500));
    const second = await readBeat();
    const write = async (nodeId, dataType, value) =>
      (await session.write({
        nodeId,
        attributeId: AttributeIds.Value,
        value: { value: { dataType, value } },
      })).name;
    const inputWrite = await write(input, DataType.Float, Number(inputValue));
    const outputWrite = await write(output, DataType.UInt32, 0);
    await session.close();
    console.log(JSON.stringify({
      beats: [first, second], input_write: inputWrite, output_write: outputWrite,
    }));
  } finally {
    await client.disconnect();
  }
}

main().then(
  () => process.exit(0),
  (err) => {
    console.error(`node-opcua client: ${err.message}`);
    process.exit(1);
  },
);
