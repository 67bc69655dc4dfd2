# A Kubernetes Indexed Job that repairs one dataset in 4 parts, one per completion index, and merges
# them when the last part is done, into the file a single machine would write (byte for byte).
#
#   kubectl apply -f examples/cluster/k8s_indexed_job.yaml
#
# Each pod runs `declash repair --part auto/4`: JOB_COMPLETION_INDEX (0..3) is set by Kubernetes, the
# count (4) must equal `completions`. The pod that completes the set (counted under flock on the shared
# volume) runs `declash merge`. A failed pod leaves no part file and is retried for its index alone
# (backoffLimitPerIndex). The image needs declash and flock (util-linux); /data is a ReadWriteMany volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: declash-repair
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: declash
          image: declash:latest
          resources:
            requests: {cpu: "8", memory: 4Gi}
          env:
            - {name: INPUT, value: /data/corpus.h5}
            - {name: OUTPUT, value: /data/corpus.clean.h5}
            - {name: PARTS, value: /data/corpus.clean.h5.parts}
            - {name: COUNT, value: "4"}
          command: ["/bin/bash", "-c"]
          args:
            - |
              # --- script begin (tests/cli/parts_test.cpp runs these lines)
              set -euo pipefail
              mkdir -p "$PARTS"
              declash repair "$INPUT" -o "$PARTS/part-$JOB_COMPLETION_INDEX.h5" --part "auto/$COUNT" --force --quiet ${DECLASH_FLAGS:-}
              done_parts=$(flock "$PARTS/.lock" bash -c 'ls "$1"/part-*.h5 | wc -l' _ "$PARTS")
              if [ "$done_parts" -eq "$COUNT" ]; then
                flock "$PARTS/.lock" bash -c '[ -e "$2" ] || declash merge "$1"/part-*.h5 -o "$2" --quiet' _ "$PARTS" "$OUTPUT"
              fi
              # --- script end
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: declash-data}
