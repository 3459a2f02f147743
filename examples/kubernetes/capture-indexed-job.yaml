# One shard of a capture run per completion index (a Kubernetes Indexed Job): the pod's
# JOB_COMPLETION_INDEX gives I and `--shard k8s/8` gives N = completions. The volume must be
# shared by the pods (ReadWriteMany); when the job has completed, run the merge once:
#   overturn merge /data/results/cluster
# The image is one you build with the overturn binary and the bodies/ directory in /work.
apiVersion: batch/v1
kind: Job
metadata:
  name: overturn-capture
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: shard
          image: registry.example.org/overturn:latest
          workingDir: /work
          command: ["overturn", "capture", "bodies/rotor_case1.toml",
                    "--engine", "batch", "--samples", "100000", "--eps", "1e-3", "--seed", "1",
                    "--threads", "2", "--shard", "k8s/8", "--out", "/data/results/cluster"]
          resources:
            requests: {cpu: "2"}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: overturn-results}
