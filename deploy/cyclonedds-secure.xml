<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS Security for SpinGrasp: authentication (PKI-DH), access control (signed governance and
  permissions) and encryption (AES-GCM), with the built-in plugins. A fragment: combine it with the
  network configuration, later files refine earlier ones:

    export SPINGRASP_SECURITY_DIR=/etc/spingrasp/security   # made by deploy/make-security.sh
    export SPINGRASP_IDENTITY=worker                         # a folder in it: coordinator, worker, ...
    export CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds-cluster.xml,file:///path/to/deploy/cyclonedds-secure.xml

  - ${SPINGRASP_SECURITY_DIR} and ${SPINGRASP_IDENTITY} are expanded by Cyclone when it reads the
    file, so one file serves every process; each process picks its identity by environment.
  - The governance (make-security.sh) refuses unauthenticated participants and encrypts discovery,
    liveliness and data; a participant without these files, or with a certificate of another CA,
    matches nobody: it receives no samples and its samples are dropped.
  - Library paths: Debian 12 installs the plugins outside the loader's path
    (/usr/lib/x86_64-linux-gnu/libddsc0debian); SPINGRASP_DDS_SECURITY_LIB overrides that folder.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="${SPINGRASP_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${SPINGRASP_SECURITY_DIR}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${SPINGRASP_SECURITY_DIR}/${SPINGRASP_IDENTITY}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${SPINGRASP_SECURITY_DIR}/${SPINGRASP_IDENTITY}/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="${SPINGRASP_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${SPINGRASP_SECURITY_DIR}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${SPINGRASP_SECURITY_DIR}/governance.p7s</Governance>
        <Permissions>file:${SPINGRASP_SECURITY_DIR}/${SPINGRASP_IDENTITY}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="${SPINGRASP_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
